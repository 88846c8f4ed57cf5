# The Baton demo: securing-a-building over Zenoh, one container per part.
#
#   router    the Zenoh router every other part connects to
#   world     the simulation; waits for 8 agents and 1 viz, runs the plan,
#             writes /out/report.json and exits (0 when the plan finished)
#   agents-a  robots 1..4 (the plan comes from the world)
#   agents-b  robots 5..8
#   viz       records the run to /out/securing-a-building.rrd
#
# Start it with deploy/compose/run.sh (it builds the `baton:local` image
# first and checks the outputs); see docs/deploy.md.
#
# Environment (run.sh sets them):
#   BATON_IMAGE  the image (default baton:local)
#   BATON_OUT    the host folder mounted at /out (default ./out, beside this file)
#   RUST_LOG     log filter of every part (default info)

# Settings every service shares.
x-baton: &baton
  image: ${BATON_IMAGE:-baton:local}
  # docker's own init (tini, injected from the host) as PID 1: it forwards
  # signals to baton and reaps it.
  init: true
  # `docker stop` sends SIGTERM: every baton part shuts down cleanly on it
  # within 2 s (the world writes its report, the viz flushes its recording).
  stop_grace_period: 5s
  environment:
    RUST_LOG: ${RUST_LOG:-info}

services:
  router:
    <<: *baton
    command: baton router --listen tcp/0.0.0.0:7447

  world:
    <<: *baton
    command: baton world securing-a-building --connect tcp/router:7447 --wait-for-viz 1 --report /out/report.json
    volumes:
      - ${BATON_OUT:-./out}:/out
    depends_on:
      - router

  # To split the robots differently, change the --ids ranges (or add an
  # agents-c service); together they must host each of robots 1..8 once.
  agents-a:
    <<: *baton
    command: baton agent --connect tcp/router:7447 --ids 1..=4
    depends_on:
      - router

  agents-b:
    <<: *baton
    command: baton agent --connect tcp/router:7447 --ids 5..=8
    depends_on:
      - router

  viz:
    <<: *baton
    command: baton viz --connect tcp/router:7447 --save /out/securing-a-building.rrd
    volumes:
      - ${BATON_OUT:-./out}:/out
    depends_on:
      - router
