# Discovery through a Fast DDS discovery server instead of multicast: for
# networks that do not carry multicast. Every participant is its client
# (ROS_DISCOVERY_SERVER, read by Fast DDS itself); clients resolve the
# server's name once, when they start, hence depends_on.
#   docker-compose -f deploy/docker-compose.yml -f deploy/docker-compose.ds.yml up -d
version: "3.7"

x-client: &client
  environment:
    SHOAL_DDS: fastdds
    ROS_DISCOVERY_SERVER: ds:11811
  depends_on: [ds]

services:
  ds:
    image: ${SHOAL_IMAGE:-shoal:latest}
    init: true
    stop_signal: SIGINT
    command: fast-discovery-server -i 0 -l 0.0.0.0 -p 11811
  world: *client
  console: *client
  robot: *client
  farm-1: *client
  farm-2: *client
