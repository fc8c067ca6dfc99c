# Discovery through a Fast DDS discovery server instead of multicast: for
# networks that do not carry multicast. Every participant is its client
# (SHOAL_DISCOVERY_SERVER, i.e. --discovery-server): it looks the name "ds" up
# every second and follows the server when it comes back on a new address.
# The server's id is the last byte of its address, as the clients expect: a
# server on a new address is a new server to Fast DDS, which can add one to a
# running participant but not move one. It is a backup server: what it has
# discovered is kept in /out/ds and read back when it restarts (a crashed
# server restarted in place otherwise knows no one until every client's
# lease on it runs out, and a newcomer meets only some of the fleet).
#   docker-compose -f deploy/docker-compose.yml -f deploy/docker-compose.ds.yml up -d
version: "3.7"

x-client: &client
  environment:
    SHOAL_DDS: fastdds
    SHOAL_DISCOVERY_SERVER: ds:11811
  depends_on: [ds]

services:
  ds:
    image: ${SHOAL_IMAGE:-shoal:latest}
    init: true
    stop_signal: SIGINT
    restart: on-failure
    volumes:
      - ${SHOAL_OUT:-./out}:/out
    command: ["sh", "-c", "mkdir -p /out/ds && cd /out/ds && exec fast-discovery-server -b -i \"$$(hostname -i | awk '{print $$1}' | cut -d. -f4)\" -l 0.0.0.0 -p 11811"]
  world: *client
  console: *client
  robot: *client
  farm-1: *client
  farm-2: *client
