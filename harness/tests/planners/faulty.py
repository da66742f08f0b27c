"""A planner that misbehaves on purpose, one way per argument, at servo tick 3 (after answering
ticks 0-2 with zero velocities); the fault tests check what the harness makes of each.

    python3 faulty.py crash|hang|garbage|wrong_joints|nan|early_exit|error|hang_hello
"""

import json
import sys
import time

fault = sys.argv[1]
print("faulty.py: starting, fault = %s" % fault, file=sys.stderr)
for line in sys.stdin:
    message = json.loads(line)
    if message["type"] == "hello":
        if fault == "hang_hello":
            time.sleep(60)
        sys.stdout.write(json.dumps({"type": "ready", "name": "faulty", "mode": "servo"}) + "\n")
    elif message["type"] == "state":
        qdot = [0.0] * 7
        if message["tick"] == 3:
            print("faulty.py: about to %s at t = %s" % (fault, message["t_s"]), file=sys.stderr)
            sys.stderr.flush()
            if fault == "crash":
                raise ZeroDivisionError("division by zero, on purpose")
            if fault == "hang":
                time.sleep(60)
            if fault == "garbage":
                sys.stdout.write("this is not json\n")
                sys.stdout.flush()
                continue
            if fault == "wrong_joints":
                qdot = [0.0] * 6
            if fault == "nan":
                qdot[2] = float("nan")
            if fault == "early_exit":
                sys.exit(0)
            if fault == "error":
                sys.stdout.write(json.dumps({"type": "error", "message": "no solution for this pose"}) + "\n")
                sys.stdout.flush()
                continue
        sys.stdout.write(json.dumps({"type": "command", "qdot_rad_s": qdot}) + "\n")
    elif message["type"] == "end":
        break
    sys.stdout.flush()
