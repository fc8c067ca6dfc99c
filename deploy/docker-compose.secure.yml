# DDS-Security for the whole fleet (common/security/README.md): the keystore
# tools/make-certs made, mounted read-only at /keys, and every service's
# --security through SHOAL_SECURITY. Each service authenticates with its own
# enclave (world, console, farm-1, farm-2). The scaled robots share the
# robot-claimant identity: a container learns its robot id only by claiming
# it over DDS, after its participant, and so its identity, exists. Their grant
# is a robot's (topics, not ids), so a shared identity grants nothing more.
#   tools/make-certs keys --robots 19 --farm 2
#   SHOAL_KEYS=$PWD/keys docker-compose -f deploy/docker-compose.yml -f deploy/docker-compose.secure.yml up -d
# Not with docker-compose.ds.yml: the discovery server has no identity, and
# secure participants refuse an unauthenticated one.
version: "3.7"

x-secure: &secure
  volumes:
    - ${SHOAL_KEYS:?set SHOAL_KEYS to a keystore made by tools/make-certs}:/keys:ro
  environment:
    SHOAL_DDS: fastdds
    SHOAL_SECURITY: /keys

services:
  world: *secure
  console: *secure
  robot: *secure
  farm-1: *secure
  farm-2: *secure
