"""A planner that misbehaves on purpose, one way per argument, at servo tick 3 (after answering
ticks 0-2 with zero velocities); the fault tests check what the harness makes of each.

    python3 faulty.py crash|hang|garbage|wrong_joints|nan|early_exit|keep_stdout|error|hang_hello|node_error
    python3 faulty.py flood|twice|binary|close_stdout|deaf|slow|close_stdin

and, for the faults that let the run complete (the marks of issue 34):

    python3 faulty.py detach|scrub|linger|exit3|clamp|labels

detach starts `sleep 1000` in a session of its own (outside the planner's process group) and
leaves it; scrub does the same with `sleep 1001` and an environment of its own (no token:
only the planner's cgroup, or the harness as subreaper, can find it); linger stays 30 s after `end`; exit3 exits with status 3 after `end`; clamp answers
tick 3 with 1e300 rad/s on joint 2; labels sets a label of its own, a new one, on every
command. node_error prints an error as Node does (the message
first, a stack of ten lines after) and exits with status 1. flood writes 50 MB without a
newline; twice answers tick 3 twice; binary answers with NUL, an escape and bytes that are not
UTF-8; close_stdout closes its stdout and keeps running; close_stdin answers tick 3, closes its stdin and
keeps running; deaf never reads its stdin; slow answers
every tick in 0.3 s (each within its timeout_s, the run not within run_timeout_s).
"""

import json
import os
import subprocess
import sys
import time

fault = sys.argv[1]
print("faulty.py: starting, fault = %s" % fault, file=sys.stderr)
if fault == "deaf":
    time.sleep(60)
for line in sys.stdin:
    message = json.loads(line)
    if message["type"] == "hello":
        if fault == "hang_hello":
            time.sleep(60)
        if fault == "detach":
            subprocess.Popen(["sleep", "1000"], start_new_session=True)
        if fault == "scrub":
            subprocess.Popen(["sleep", "1001"], start_new_session=True, env={"PATH": os.environ.get("PATH", "/bin")})
        sys.stdout.write(json.dumps({"type": "ready", "name": "faulty", "mode": "servo"}) + "\n")
    elif message["type"] == "state":
        qdot = [0.0] * 7
        if fault == "slow":
            time.sleep(0.3)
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
            if fault == "keep_stdout":
                # A child that inherits stdout and outlives the planner.
                subprocess.Popen(["sleep", "30"])
                sys.exit(0)
            if fault == "clamp":
                qdot[2] = 1e300
            if fault == "node_error":
                print("Error: boom, as Node prints it", file=sys.stderr)
                for k in range(10):
                    print("    at Socket.emit (node:events:%d:28)" % k, file=sys.stderr)
                print("Node.js v20.20.2", file=sys.stderr)
                sys.exit(1)
            if fault == "flood":
                # 50 MB without a newline, then silence.
                sys.stdout.write("x" * (50 << 20))
                sys.stdout.flush()
                time.sleep(60)
            if fault == "twice":
                sys.stdout.write(json.dumps({"type": "command", "qdot_rad_s": qdot}) + "\n")
            if fault == "binary":
                sys.stdout.buffer.write(b"\x00\x1b[31m\xff\xfe not json\n")
                sys.stdout.flush()
                continue
            if fault == "close_stdout":
                sys.stdout.close()
                os.close(1)
                time.sleep(60)
            if fault == "close_stdin":
                # Answers tick 3, then stops reading and keeps running.
                sys.stdout.write(json.dumps({"type": "command", "qdot_rad_s": qdot}) + "\n")
                sys.stdout.flush()
                sys.stdin.close()
                os.close(0)
                time.sleep(60)
            if fault == "error":
                sys.stdout.write(json.dumps({"type": "error", "message": "no solution for this pose"}) + "\n")
                sys.stdout.flush()
                continue
        command = {"type": "command", "qdot_rad_s": qdot}
        if fault == "labels":
            command["labels"] = {"label_%06d" % message["tick"]: True}
        sys.stdout.write(json.dumps(command) + "\n")
    elif message["type"] == "end":
        if fault == "linger":
            time.sleep(30)
        if fault == "exit3":
            sys.exit(3)
        break
    sys.stdout.flush()
