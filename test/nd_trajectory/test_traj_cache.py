"""The DNN cache (.npz): loaded without pickle, checked against the content hash stored in the file;
a damaged or altered entry is never used: a warning, then the network is trained again."""

import numpy as np
import pytest

from nd_trajectory import training
from nd_trajectory.dnn import HASH_KEY, DynamicNeuralNetwork, content_hash
from nd_trajectory.errors import TrajectoryError
from nd_trajectory.spec import DnnSpec
from nd_trajectory.training import build_dnn, load_or_train

SMALL = {"tasks": ["ee"], "task.ee.curve": "circle", "training.max_iterations": 25,
         "training.samples_per_cycle": 120, "oscillator.substep_s": 0.004}


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    dnn, _ = build_dnn(DnnSpec.from_mapping(SMALL))
    return dnn, dnn.save(tmp_path_factory.mktemp("dnn") / "dnn.npz")


def arrays_of(path):
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def test_the_file_carries_the_hash_of_its_arrays(saved):
    _, path = saved
    arrays = arrays_of(path)
    stored = str(arrays.pop(HASH_KEY))
    assert stored == content_hash(arrays) and len(stored) == 64
    DynamicNeuralNetwork.load(path)


@pytest.mark.parametrize("change, error", [
    (lambda arrays: arrays.update({"task0.W1": arrays["task0.W1"] + 1e-12}), "content hash"),  # the old hash kept
    (lambda arrays: arrays.pop(HASH_KEY), "no content hash"),
    (lambda arrays: arrays.update(meta_json=np.array([{"format": "x"}], dtype=object)), "cannot read DNN file"),
], ids=["an_altered_weight_is_detected", "a_file_without_a_hash_is_refused", "pickled_objects_are_never_loaded"])
def test_a_changed_file_is_refused(saved, tmp_path, change, error):
    """One weight changed, the hash removed, or an object array (which needs pickle to load) added."""
    _, path = saved
    arrays = arrays_of(path)
    change(arrays)
    np.savez(tmp_path / "changed.npz", **arrays)
    with pytest.raises(TrajectoryError, match=error):
        DynamicNeuralNetwork.load(tmp_path / "changed.npz")


@pytest.mark.parametrize("damage", ["truncate", "garbage", "empty"])
def test_a_damaged_file_is_refused(saved, tmp_path, damage):
    _, path = saved
    data = path.read_bytes()
    target = tmp_path / "damaged.npz"
    target.write_bytes({"truncate": data[: len(data) // 2], "garbage": b"PK\x03\x04" + bytes(range(256)) * 4,
                        "empty": b""}[damage])
    with pytest.raises(TrajectoryError):
        DynamicNeuralNetwork.load(target)


def test_a_corrupt_cache_entry_is_retrained_with_a_warning(tmp_path):
    spec = DnnSpec.from_mapping(SMALL)
    first = load_or_train(spec, tmp_path)
    npz = next(tmp_path.glob("*.npz"))
    arrays = arrays_of(npz)
    arrays["task0.W0"] = np.zeros_like(arrays["task0.W0"])  # tampered: the hash no longer matches
    np.savez(npz, **arrays)
    warnings: list[str] = []
    again = load_or_train(spec, tmp_path, warn=warnings.append)
    assert len(warnings) == 1 and "rejected" in warnings[0] and "content hash" in warnings[0]
    # retrained (deterministic for the seed) and the entry replaced: it loads cleanly now
    assert np.array_equal(again.to_arrays()["task0.W0"], first.to_arrays()["task0.W0"])
    DynamicNeuralNetwork.load(npz)


def test_the_default_warning_is_a_runtime_warning(tmp_path, monkeypatch):
    spec = DnnSpec.from_mapping(SMALL)
    npz = tmp_path / f"dnn-{spec.digest(training.TRAINING_CODE_VERSION)}.npz"
    npz.write_bytes(b"not a zip file")
    with pytest.warns(RuntimeWarning, match="DNN cache entry rejected"):
        load_or_train(spec, tmp_path)
