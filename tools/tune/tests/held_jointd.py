#!/usr/bin/python3
"""jointd for the kill tests, held at the start of a trial on request, so that a worker is
killed mid-trial with no race against the trial's end: runs $HELD_JOINTD (the real binary or the
stand-in) with its arguments. While the file $HELD_JOINTD_HOLD exists, a trial's run (one with
--report) first appends its worker's pid to that file's ".held" and waits for the file to go; a
run whose worker died meanwhile ends there. --describe and --check pass straight through."""
import os
import sys
import time


def main() -> int:
    hold = os.environ.get("HELD_JOINTD_HOLD", "")
    if hold and "--report" in sys.argv and os.path.exists(hold):
        worker = os.getppid()
        with open(hold + ".held", "a") as f:
            f.write(f"{worker}\n")
        while os.path.exists(hold):
            if os.getppid() != worker:
                print("held jointd: its worker died while it was held", file=sys.stderr)
                return 1
            time.sleep(0.05)
    target = os.environ["HELD_JOINTD"]
    os.execv(target, [target] + sys.argv[1:])
    return 1  # not reached: execv replaces this process or raises


if __name__ == "__main__":
    sys.exit(main())
