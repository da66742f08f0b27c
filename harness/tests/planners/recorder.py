"""A planner that writes every line it reads and every line it writes to a file, for the
schema test (harness/tests/protocol_schema.rs):

    python3 recorder.py servo|plan|error LOG

servo answers each state with zero velocities and a label; plan sends a trajectory that holds
the start; error answers tick 5 with an error.
"""

import json
import sys

mode, log_path = sys.argv[1], sys.argv[2]
log = open(log_path, "w")


def send(message):
    line = json.dumps(message)
    log.write(line + "\n")
    log.flush()
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


for line in sys.stdin:
    log.write(line.strip() + "\n")
    message = json.loads(line)
    if message["type"] == "hello":
        send({"type": "ready", "name": "recorder", "version": "1", "mode": "plan" if mode == "plan" else "servo"})
        if mode == "plan":
            q = message["task"]["start_q_rad"]
            duration = message["task"]["duration_s"]
            send({"type": "trajectory", "t_s": [0.0, duration], "q_rad": [q, q], "qdot_rad_s": [[0.0] * 7] * 2})
    elif message["type"] == "state":
        if mode == "error" and message["tick"] == 5:
            send({"type": "error", "message": "gave up on purpose"})
            continue
        send({"type": "command", "qdot_rad_s": [0.0] * 7, "labels": {"singular": False, "holding": True}})
    elif message["type"] == "end":
        break
log.close()
