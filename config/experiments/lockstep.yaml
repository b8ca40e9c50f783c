# Included by every experiment: a lockstep run steps the simulation as fast as it can, so its
# control thread never sleeps. Under SCHED_FIFO it would starve its own telemetry writer (rows
# dropped) and anything else on its core; normal scheduling loses nothing, the run is the same.
daemon: {rt_priority: 0}
