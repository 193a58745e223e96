# rosdep keys the packages declare that rosdep's own lists (ros/rosdistro rosdep/*.yaml) do not
# have: pip packages, named the way rosdep's python.yaml names them. To resolve them with rosdep,
# add this file as a source: echo "yaml file://$PWD/rosdep.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-nd.list
# and run `rosdep update`. `make setup` installs the same packages from requirements.lock.
python3-distributed-pip:
  debian:
    pip:
      packages: [distributed]
  ubuntu:
    pip:
      packages: [distributed]
python3-imageio-ffmpeg-pip:
  debian:
    pip:
      packages: [imageio-ffmpeg]
  ubuntu:
    pip:
      packages: [imageio-ffmpeg]
python3-lz4-pip:
  debian:
    pip:
      packages: [lz4]
  ubuntu:
    pip:
      packages: [lz4]
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-zstandard-pip:
  debian:
    pip:
      packages: [zstandard]
  ubuntu:
    pip:
      packages: [zstandard]
