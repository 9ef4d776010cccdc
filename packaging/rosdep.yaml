# rosdep rules for the Python packages of puma560-ros that rosdistro has no key for: installed
# from PyPI (pip), at the versions constraints.txt pins. Register them once, then update:
#   echo "yaml file://$PWD/packaging/rosdep.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-puma560.list
#   rosdep update && rosdep install --from-paths ros_ws/src --ignore-src -y
python3-mcap-pip:
  ubuntu:
    pip:
      packages: [mcap]
python3-rosbags-pip:
  ubuntu:
    pip:
      packages: [rosbags]
python3-foxglove-sdk-pip:
  ubuntu:
    pip:
      packages: [foxglove-sdk]
python3-dask-pip:
  ubuntu:
    pip:
      packages: [dask]
python3-distributed-pip:
  ubuntu:
    pip:
      packages: [distributed]
