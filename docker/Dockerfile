# A full ROS 2 Jazzy image that colcon-builds the workspace (where a Docker engine exists;
# the project's development machines have none, so this file is kept small and unbuilt here).
#   docker build -f docker/Dockerfile -t puma560-ros .
#   docker run --rm -it puma560-ros ros2 run puma_tools puma openloop --volts 0 0 0 --duration 1
FROM ros:jazzy

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
WORKDIR /ws
COPY ros_ws/src src
COPY packaging/rosdep.yaml /etc/ros/rosdep/puma560.yaml

# System dependencies from the package.xml files (numpy, scipy, yaml, matplotlib, messages,
# launch); the keys rosdistro lacks (packaging/rosdep.yaml: mcap, rosbags, foxglove-sdk, dask,
# distributed, from PyPI) are installed by pip at the versions of requirements.txt instead of
# rosdep's unpinned ones.
RUN apt-get update \
 && echo "yaml file:///etc/ros/rosdep/puma560.yaml" > /etc/ros/rosdep/sources.list.d/50-puma560.list \
 && rosdep update --rosdistro jazzy \
 && rosdep install --from-paths src --ignore-src -y --rosdistro jazzy \
    --skip-keys "python3-mcap-pip python3-rosbags-pip python3-foxglove-sdk-pip python3-dask-pip python3-distributed-pip" \
 && apt-get install -y --no-install-recommends python3-pip \
 && pip install --no-cache-dir --break-system-packages mcap==1.6.0 zstandard==0.26.0 \
    rosbags==0.11.9 foxglove-sdk==0.30.3 dask==2026.11.0 distributed==2026.11.0 \
 && rm -rf /var/lib/apt/lists/*

RUN source /opt/ros/jazzy/setup.bash && colcon build --symlink-install

RUN echo 'source /ws/install/setup.bash' >> /root/.bashrc
ENTRYPOINT ["/bin/bash", "-c", "source /ws/install/setup.bash && exec \"$@\"", "--"]
# colcon installs console scripts in install/<package>/lib/<package>, not on PATH: ros2 run.
CMD ["ros2", "run", "puma_tools", "puma", "--help"]
