# A full ROS 2 Jazzy image that colcon-builds the workspace (where a Docker engine exists;
# the project's development machines have none, so this file is kept small and unbuilt here).
#   docker build -f docker/Dockerfile -t puma560-ros .
#   docker run --rm -it puma560-ros puma openloop --volts 0 0 0 --duration 1
FROM ros:jazzy

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
WORKDIR /ws
COPY ros_ws/src src

# System dependencies from the package.xml files (numpy, scipy, yaml, matplotlib, messages),
# then the Python-only ones that have no rosdep key (versions as in requirements.txt).
RUN apt-get update \
 && rosdep update --rosdistro jazzy \
 && rosdep install --from-paths src --ignore-src -y --rosdistro jazzy \
 && apt-get install -y --no-install-recommends python3-pip \
 && pip install --no-cache-dir --break-system-packages mcap==1.6.0 zstandard==0.26.0 \
    rosbags==0.11.9 \
 && rm -rf /var/lib/apt/lists/*

RUN source /opt/ros/jazzy/setup.bash && colcon build --symlink-install

RUN echo 'source /ws/install/setup.bash' >> /root/.bashrc
ENTRYPOINT ["/bin/bash", "-c", "source /ws/install/setup.bash && exec \"$@\"", "--"]
CMD ["puma", "--help"]
