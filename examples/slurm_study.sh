#!/usr/bin/env bash
# A study as a Slurm job array: each array task runs one shard of the study's runs into the shared
# result folder; the shard that finishes last writes scores.csv and runs.csv (myoknee study --merge
# writes them again at any time). Submit from the repository root:
#   sbatch --array=0-7 examples/slurm_study.sh examples/study.xml /shared/study-out
#SBATCH --job-name=myoknee-study
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
set -euo pipefail
study="${1:?study file}"
out="${2:?result folder (on a file system every node sees)}"
shards="${SLURM_ARRAY_TASK_COUNT:?submit as a job array (sbatch --array=0-N)}"
myoknee study "$study" --out "$out" --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "${SLURM_ARRAY_TASK_ID}/${shards}" --resume
# The same with MPI instead (one process per rank, ranks read from the environment):
#   mpirun -n 8 myoknee study "$study" --out "$out" --jobs 1
