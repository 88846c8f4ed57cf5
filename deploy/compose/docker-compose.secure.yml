# The secure variant of the demo (docs/security.md): every part links by
# mutual TLS inside QUIC to the router and holds only its own certificate;
# the router and every client enforce the access control (agent K's
# certificate may publish only agent K's keys).
#
#   SECURE=1 deploy/compose/run.sh
#
# run.sh makes the certificates with `baton certs` and gives each service a
# folder of its own (BATON_CERTS/<service>: ca.pem, access.json5 and that
# part's key pairs), mounted read-only at /certs. Applied on top of
# docker-compose.yml: only the commands and the mounts change.

services:
  router:
    command: baton router --listen quic/0.0.0.0:7447 --secure /certs
    volumes:
      - ${BATON_CERTS:?run.sh sets BATON_CERTS}/router:/certs:ro

  world:
    command: baton world securing-a-building --connect quic/router:7447 --secure /certs --wait-for-viz 1 --report /out/report.json
    volumes:
      - ${BATON_CERTS:?}/world:/certs:ro

  agents-a:
    command: baton agent --connect quic/router:7447 --ids 1..=4 --secure /certs
    volumes:
      - ${BATON_CERTS:?}/agents-a:/certs:ro

  agents-b:
    command: baton agent --connect quic/router:7447 --ids 5..=8 --secure /certs
    volumes:
      - ${BATON_CERTS:?}/agents-b:/certs:ro

  viz:
    command: baton viz --connect quic/router:7447 --secure /certs --save /out/securing-a-building.rrd
    volumes:
      - ${BATON_CERTS:?}/viz:/certs:ro
