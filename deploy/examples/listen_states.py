#!/usr/bin/env python3
"""Listen to a Baton swarm with the official Python Zenoh client and print
what its agents say, decoded with cbor2: proof that Baton's wire format is
readable without Baton.

    pip install "eclipse-zenoh==1.10.*" cbor2
    python3 deploy/examples/listen_states.py --connect tcp/127.0.0.1:7447 \
        [--swarm demo] [--count 50] [--seconds 30]

It subscribes to baton/<swarm>/agent/*/state (messages `baton.AgentState/v1`:
a CBOR map with string keys: id, seq, time, pose {position [x, y], heading},
velocity [x, y], phase {k, mode}, consensus, facts, relayed), prints one line
per state and, at the end, one summary line:

    SUMMARY states=<n> agents=<comma-separated ids> undecodable=<m>

Multicast scouting is off: it connects only to the endpoints given.
"""
import argparse
import json
import sys
import threading
import time

import cbor2
import zenoh


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--connect", action="append", required=True,
                    help="a zenoh endpoint of the swarm, e.g. tcp/127.0.0.1:7447")
    ap.add_argument("--swarm", default="demo", help="the swarm name S in baton/S/...")
    ap.add_argument("--count", type=int, default=0,
                    help="stop after this many states (0: run until --seconds)")
    ap.add_argument("--seconds", type=float, default=30.0, help="stop after this long")
    ap.add_argument("--quiet", action="store_true", help="print only the summary")
    ap.add_argument("--ready-token", default=None,
                    help="once subscribed, declare this liveliness token and print READY "
                         "(lets a test start the swarm only when the listener hears it)")
    args = ap.parse_args()

    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps("peer"))
    conf.insert_json5("connect/endpoints", json.dumps(args.connect))
    conf.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:0"]))
    conf.insert_json5("scouting/multicast/enabled", "false")

    lock = threading.Lock()
    agents = set()
    counts = {"states": 0, "undecodable": 0}
    done = threading.Event()

    def on_state(sample: zenoh.Sample) -> None:
        try:
            msg = cbor2.loads(sample.payload.to_bytes())
            agent, pose, phase = msg["id"], msg["pose"], msg["phase"]
        except Exception:  # a malformed payload is counted, never fatal
            with lock:
                counts["undecodable"] += 1
            return
        with lock:
            counts["states"] += 1
            agents.add(agent)
            if args.count and counts["states"] >= args.count:
                done.set()
        if not args.quiet:
            x, y = pose["position"]
            print(f"agent {agent} seq {msg.get('seq')} t={msg.get('time', 0.0):.2f}s "
                  f"at ({x:+.3f}, {y:+.3f}) phase {phase['k']}/{phase['mode']} "
                  f"consensus {msg.get('consensus', 0.0):.3f} "
                  f"[{sample.encoding}]", flush=True)

    with zenoh.open(conf) as session:
        sub = session.declare_subscriber(f"baton/{args.swarm}/agent/*/state", on_state)
        token = None
        if args.ready_token:
            token = session.liveliness().declare_token(args.ready_token)
            print("READY", flush=True)
        done.wait(timeout=args.seconds)
        sub.undeclare()
        if token is not None:
            token.undeclare()
    with lock:
        ids = ",".join(str(a) for a in sorted(agents))
        print(f"SUMMARY states={counts['states']} agents={ids} "
              f"undecodable={counts['undecodable']}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
