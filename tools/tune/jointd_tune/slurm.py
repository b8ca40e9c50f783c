"""The cluster backend: an sbatch job array whose every task is one Optuna worker on the study's
shared storage. Slurm schedules, Optuna coordinates; nothing here does either."""
from __future__ import annotations

import os
import shlex
import subprocess
import sys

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


def submit(script_path: str, wait: bool) -> str:
    """sbatch's job id; with wait, returns when every task has ended."""
    command = ["sbatch", "--parsable"] + (["--wait"] if wait else []) + [script_path]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0 and not (wait and done.stdout.strip()):
        sys.exit(f"jointd-tune submit: {' '.join(command)} failed: {done.stderr.strip()}")
    return done.stdout.strip().split(";")[0]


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
