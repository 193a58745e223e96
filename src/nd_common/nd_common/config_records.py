"""Configuration records: a package's parameters declared once, as frozen dataclasses.

A record is a ``@dataclass(frozen=True)`` subclass of :class:`ConfigRecord` whose fields carry their
parameter's metadata (:func:`setting`: description, bounds, choices, check). From it derive

* the parameter schema (:meth:`ConfigRecord.params`: the :class:`~nd_common.params.Param` entries,
  names and defaults), which the node declares and the orchestrator's preflight validates against;
* the typed values (:meth:`ConfigRecord.from_params`: validated once, through
  :meth:`~nd_common.params.Schema.validate`, a ConfigError names the bad key).

Field kinds: :func:`setting` (one parameter ``prefix.name``), :func:`nested` (a record under a
prefix, ``pd.*``; ``name=""`` merges its keys into the parent's), :func:`named_groups` (records
whose names come from the configuration, ``nac.groups.<name>.<field>``) and :func:`joint_values`
(a per-joint gain: the list ``key`` or the map ``key.<joint>``). List values are tuples in a record.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar, Self, TypeVar

import numpy as np

from nd_common.errors import ConfigError
from nd_common.params import Param, Schema

_META = "nd_param"
R = TypeVar("R", bound="ConfigRecord")


@dataclass(frozen=True)
class _Field:
    """How one record field maps to parameters."""

    role: str  # "value", "record", "groups" or "joints"
    name: str | None  # the key segment; None: the field name
    description: str = ""
    default: Any = None  # the Param default (lists as lists)
    options: Mapping[str, Any] = field(default_factory=dict)  # further Param arguments
    record: type[ConfigRecord] | None = None
    item_options: Mapping[str, Any] = field(default_factory=dict)  # joint_values: one joint's entry


def _plain(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def _frozen(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


def setting(default: Any, description: str, *, name: str | None = None, kind: str = "",
            minimum: float | None = None, maximum: float | None = None, choices: Sequence[Any] | None = None,
            length: int | None = None, check: Callable[[Any], str | None] | None = None,
            required: bool = False) -> Any:
    """One parameter. ``default`` is the schema default (a list default is a tuple in the record);
    ``required``: the field has no record default (a group's member that must be given)."""
    meta = _Field("value", name, description, _plain(default),
                  {"kind": kind, "minimum": minimum, "maximum": maximum, "length": length, "check": check,
                   "choices": tuple(choices) if choices is not None else None, "required": required})
    if required:
        return field(metadata={_META: meta})
    return field(default=_frozen(default), metadata={_META: meta})


def nested(record: type[R], *, name: str | None = None) -> Any:
    """A record under the prefix ``name`` (default: the field name; ``""``: no prefix)."""
    return field(default_factory=record, metadata={_META: _Field("record", name, record=record)})


def named_groups(record: type[R], *, name: str | None = None) -> Any:
    """Records named by the configuration: ``<prefix>.<name>.<field>``, in configuration order."""
    return field(default_factory=lambda: MappingProxyType({}),
                 metadata={_META: _Field("groups", name, record=record)})


@dataclass(frozen=True)
class JointValues:
    """A per-joint parameter: the list ``key`` (one value for every joint, or one per joint in the
    node's order) or the map ``key.<joint>`` (every controlled joint, as ros2_controllers' maps)."""

    key: str
    values: tuple[float, ...]
    by_joint: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    default: tuple[float, ...] = ()

    @classmethod
    def from_snapshot(cls, snapshot: Mapping[str, Any], key: str, default: Sequence[float],
                      error_key: str | None = None) -> JointValues:
        """The list ``key`` and the map ``key.<joint>`` of validated flat parameters (``error_key``: the
        key errors name, e.g. with the node in front; default ``key``)."""
        head = key + "."
        by_joint = {k[len(head):]: float(v) for k, v in snapshot.items() if k.startswith(head) and "." not in k[len(head):]}
        values = tuple(float(v) for v in default)
        return cls(error_key or key, tuple(snapshot.get(key, values)), MappingProxyType(by_joint), values)

    def for_joints(self, joint_names: Sequence[str], noun: str = "controlled joint") -> np.ndarray:
        """One value per joint in ``joint_names`` order; a ConfigError names the key (``noun``: what
        the joints are, in the message)."""
        head = self.key + "."
        if self.by_joint:
            unknown = [j for j in self.by_joint if j not in joint_names]
            if unknown:
                raise ConfigError(f"{head}{unknown[0]}", f"is not a {noun}", known=list(joint_names))
            missing = [j for j in joint_names if j not in self.by_joint]
            if missing:
                raise ConfigError(f"{head}{missing[0]}", f"is missing: the map {self.key} needs every {noun} "
                                  f"({len(missing)} missing: {missing})")
            if self.values != self.default:
                raise ConfigError(self.key, f"is given both as a list and as a map ({head}<joint>); give one")
            return np.array([float(self.by_joint[j]) for j in joint_names])
        values = np.asarray(self.values, dtype=float)
        n = len(joint_names)
        if values.shape == (1,):
            return np.full(n, values[0])
        if values.shape != (n,):
            raise ConfigError(self.key, f"expected 1 or {n} values (one per joint), got {len(values)}")
        return values


def joint_value_params(key: str, default: Sequence[float], description: str, *,
                       check: Callable[[Any], str | None] | None = None, minimum: float | None = None,
                       item_minimum: float | None = None,
                       item_check: Callable[[Any], str | None] | None = None) -> tuple[Param, Param]:
    """The schema of a per-joint parameter: the list ``key`` (``check``, ``minimum``: of its items) and
    its map form ``key.*`` (``item_*``: of one joint's entry)."""
    return (Param(key, [float(v) for v in default], description, kind="float[]", check=check, minimum=minimum),
            Param(f"{key}.*", 1.0, f"{key} of one joint: a map keyed by joint name instead of the list (every "
                  "joint then needs an entry)", minimum=item_minimum, check=item_check))


def joint_values(default: Sequence[float], description: str, *, name: str | None = None,
                 check: Callable[[Any], str | None] | None = None, minimum: float | None = None,
                 item_minimum: float | None = None, item_check: Callable[[Any], str | None] | None = None) -> Any:
    """A per-joint value: the list parameter (``check``: of the whole list, ``minimum``: of its items)
    and its map form ``<key>.*`` (``item_minimum`` / ``item_check``: of one joint's entry)."""
    meta = _Field("joints", name, description, [float(v) for v in default],
                  {"kind": "float[]", "check": check, "minimum": minimum},
                  item_options={"minimum": item_minimum, "check": item_check})
    values = tuple(float(v) for v in default)
    return field(default=JointValues("", values, default=values), metadata={_META: meta})


def _key(prefix: str, segment: str) -> str:
    return f"{prefix}.{segment}" if prefix and segment else prefix or segment


def _fields(record: type[ConfigRecord]) -> Iterator[tuple[dataclasses.Field[Any], _Field, str]]:
    if not dataclasses.is_dataclass(record):
        raise TypeError(f"{record.__name__} is not a dataclass: decorate it with @dataclass(frozen=True)")
    for item in dataclasses.fields(record):
        meta = item.metadata.get(_META)
        if not isinstance(meta, _Field):
            raise TypeError(f"{record.__name__}.{item.name}: declare it with setting(), nested(), named_groups() "
                            "or joint_values()")
        yield item, meta, item.name if meta.name is None else meta.name


class ConfigRecord:
    """Base of the frozen configuration records (subclasses are ``@dataclass(frozen=True)``)."""

    #: Node name for the keys of errors raised by from_params (``<node>.<key>``); "" = none.
    NODE: ClassVar[str] = ""

    @classmethod
    def params(cls, prefix: str = "") -> tuple[Param, ...]:
        """The parameter schema of this record, keys under ``prefix``, in field order."""
        result: list[Param] = []
        for _item, meta, segment in _fields(cls):
            key = _key(prefix, segment)
            if meta.role == "value":
                result.append(Param(key, meta.default, meta.description, **meta.options))
            elif meta.role == "joints":
                result.extend(joint_value_params(key, meta.default, meta.description, check=meta.options["check"],
                                                 minimum=meta.options["minimum"], item_minimum=meta.item_options["minimum"],
                                                 item_check=meta.item_options["check"]))
            else:
                assert meta.record is not None
                result.extend(meta.record.params(_key(key, "*") if meta.role == "groups" else key))
        return tuple(result)

    @classmethod
    def schema(cls, node: str | None = None, extra: Sequence[Param] = ()) -> Schema:
        """The Schema of this record (with ``extra`` parameters, e.g. the ones every node has)."""
        return Schema(cls.NODE if node is None else node, [*extra, *cls.params()])

    @classmethod
    def from_params(cls, values: Mapping[str, Any], node: str | None = None) -> Self:
        """Validate ``values`` (flat ``a.b.c`` keys) once against this record's schema and return the
        record; unknown keys, wrong types and bad values raise a ConfigError naming the key."""
        return cls.from_snapshot(cls.schema(node).validate(values))

    @classmethod
    def from_snapshot(cls, snapshot: Mapping[str, Any], prefix: str = "") -> Self:
        """The record of an already validated snapshot (keys it does not own are ignored)."""
        kwargs: dict[str, Any] = {}
        for item, meta, segment in _fields(cls):
            key = _key(prefix, segment)
            if meta.role == "value":
                if key in snapshot:
                    kwargs[item.name] = _frozen(snapshot[key])
                elif meta.options.get("required"):
                    raise ConfigError(key, "is required")
            elif meta.role == "joints":
                kwargs[item.name] = JointValues.from_snapshot(snapshot, key, meta.default)
            elif meta.role == "record":
                assert meta.record is not None
                kwargs[item.name] = meta.record.from_snapshot(snapshot, key)
            else:
                assert meta.record is not None
                head = key + "."
                names = dict.fromkeys(k[len(head):].split(".", 1)[0] for k in snapshot
                                      if k.startswith(head) and "." in k[len(head):])
                kwargs[item.name] = MappingProxyType({name: meta.record.from_snapshot(snapshot, head + name)
                                                      for name in names})
        return cls(**kwargs)


