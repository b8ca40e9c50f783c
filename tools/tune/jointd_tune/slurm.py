"""The cluster backend: an sbatch job array whose every task is one Optuna worker on the study's
shared storage. Slurm schedules, Optuna coordinates; nothing here does either."""
from __future__ import annotations

import os
import shlex
import subprocess
import sys
import time

from .spec import Spec


def job_script(spec: Spec, worker_command: list[str], study_dir: str, tasks: int) -> str:
    slurm = spec.slurm
    lines = ["#!/bin/bash",
             f"#SBATCH --job-name=jointd-tune-{spec.name}",
             f"#SBATCH --array=0-{tasks - 1}",
             "#SBATCH --ntasks=1",
             f"#SBATCH --cpus-per-task={int(slurm.get('cpus_per_task', 1))}",
             f"#SBATCH --output={os.path.join(study_dir, 'slurm', 'task-%A_%a.out')}",
             f"#SBATCH --chdir={os.getcwd()}"]
    if "partition" in slurm:
        lines.append(f"#SBATCH --partition={slurm['partition']}")
    if "time" in slurm:
        lines.append(f"#SBATCH --time={slurm['time']}")
    lines += [f"#SBATCH {arg}" for arg in slurm.get("sbatch_args", [])]
    lines += ["# One Optuna worker per array task; they meet only in the study's storage.",
              "set -euo pipefail",
              "exec " + " ".join(shlex.quote(a) for a in worker_command)
              + ' --index "$SLURM_ARRAY_TASK_ID"', ""]
    return "\n".join(lines)


def submit(script_path: str) -> str:
    """sbatch's job id."""
    command = ["sbatch", "--parsable", script_path]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"jointd-tune submit: {' '.join(command)} failed: {done.stderr.strip()}")
    return done.stdout.strip().split(";")[0]


def wait(job_id: str, poll_s: float = 1.0) -> None:
    """Returns when no task of the job is left in the queue. Not `sbatch --wait`, whose looks
    at the job grow apart to 10 s: up to that much idle time at every study's end."""
    while True:
        done = subprocess.run(["squeue", "-h", "-r", "-j", job_id, "-o", "%i"],
                              capture_output=True, text=True)
        if done.returncode == 0 and not done.stdout.strip():
            return
        if done.returncode != 0 and "Invalid job id" in done.stderr:  # purged: long ended
            return
        time.sleep(poll_s)


def job_states(job_ids: list[str]) -> str:
    """Slurm's view of the study's jobs, or why it cannot be had."""
    if not job_ids:
        return ""
    try:
        done = subprocess.run(["squeue", "-h", "-r", "-j", ",".join(job_ids), "-o", "%i %T"],
                              capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as e:
        return f"squeue: {e}"
    tasks = done.stdout.split()
    states = tasks[1::2]
    if done.returncode != 0:
        return f"squeue: {done.stderr.strip()}"
    if not states:
        return f"jobs {', '.join(job_ids)}: none left in the queue"
    counts = {s: states.count(s) for s in sorted(set(states))}
    return f"jobs {', '.join(job_ids)}: " + ", ".join(f"{n} {s.lower()}" for s, n in counts.items())
