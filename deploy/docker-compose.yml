# A shoal fleet: world, console (autopilot), robots (one service, scaled) and
# two learning-farm workers. Each appends what it does to /out/events/ (the
# fleet's history: shoal history check OUT/events). Discovery is Fast DDS's multicast on the
# project's bridge network; docker-compose.ds.yml switches it to a discovery
# server. Use tools/fleet (deploy/README.md), or docker-compose by hand:
#   SHOAL_ROBOTS=20 SHOAL_FOLLOWERS=19 docker-compose -f deploy/docker-compose.yml up -d --scale robot=19
# (robot 0 is the leader, driven by the console; the followers are 1..19).
version: "3.7"

x-shoal: &shoal
  image: ${SHOAL_IMAGE:-shoal:latest}
  init: true            # the services stop on the signal, not after docker's 10 s
  stop_signal: SIGINT
  volumes:
    - ${SHOAL_OUT:-./out}:/out
  environment:
    SHOAL_DDS: fastdds

services:
  world:
    <<: *shoal
    command: >-
      shoal-world --scenario ${SHOAL_SCENARIO:-/usr/local/share/shoal/config/scenarios/fleet.txtpb}
      --domain ${SHOAL_DOMAIN:-0} --clock ${SHOAL_CLOCK:-lockstep}
      --set "formation { robots: ${SHOAL_ROBOTS:-10} }" ${SHOAL_SET:-}
      --report /out/world.json --trace /out/world.trace --event-log /out/events/world-{host}.jsonl

  console:
    <<: *shoal
    command: >-
      shoal-console --scenario ${SHOAL_SCENARIO:-/usr/local/share/shoal/config/scenarios/fleet.txtpb}
      --domain ${SHOAL_DOMAIN:-0} --autopilot
      --network ${SHOAL_NETWORK:-/usr/local/share/shoal/data/follower.txtpb} --event-log /out/events/console.jsonl
      --set "formation { robots: ${SHOAL_ROBOTS:-10} }" ${SHOAL_SET:-}

  # Scaled: every container claims a free id in 1..SHOAL_FOLLOWERS (the
  # leader is robot 0, the console's). More containers than ids stand by as
  # spares and take over the id of a robot that stops.
  robot:
    <<: *shoal
    restart: on-failure
    command: >-
      shoal-robot --claim 1-${SHOAL_FOLLOWERS:-9} --event-log /out/events/robot-{host}.jsonl
      --scenario ${SHOAL_SCENARIO:-/usr/local/share/shoal/config/scenarios/fleet.txtpb}
      --domain ${SHOAL_DOMAIN:-0} ${SHOAL_SET:-}

  farm-1:
    <<: *shoal
    command: >-
      shoal-farm --worker 1 --spool /out/farm-1 --event-log /out/events/farm-1.jsonl
      --scenario ${SHOAL_SCENARIO:-/usr/local/share/shoal/config/scenarios/fleet.txtpb} --domain ${SHOAL_DOMAIN:-0} ${SHOAL_SET:-}
  farm-2:
    <<: *shoal
    command: >-
      shoal-farm --worker 2 --spool /out/farm-2 --event-log /out/events/farm-2.jsonl
      --scenario ${SHOAL_SCENARIO:-/usr/local/share/shoal/config/scenarios/fleet.txtpb} --domain ${SHOAL_DOMAIN:-0} ${SHOAL_SET:-}
