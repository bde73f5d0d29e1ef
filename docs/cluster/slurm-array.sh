#!/usr/bin/env bash
# A rollsim sweep or adversarial campaign on a Slurm cluster: one job-array
# task per shard (`--shard K/N`, K = SLURM_ARRAY_TASK_ID), then a merge job
# that starts when every task has succeeded (`--dependency=afterok:`) and
# joins the slices with `rollsim merge` into exactly the files one unsharded
# run writes.
#
#   SHARDS=16 OUT=/shared/run1 docs/cluster/slurm-array.sh \
#       sweep scenarios/pylon_course.toml --set initial.speed_kmh=60:100:2 --set vehicle.h=1.0:2.0:0.05
#   SHARDS=16 OUT=/shared/camp docs/cluster/slurm-array.sh design --adversarial 100000
#
# Run it from the rollsim checkout on a login node; OUT must be on a file
# system every node sees. Environment:
#   SHARDS      number of slices = array tasks (required)
#   OUT         output folder: OUT/shard-K/ per task, OUT/merged/ the result (required)
#   ROLLSIM     the rollsim binary (default: target/release/rollsim, else `rollsim` on PATH)
#   CPUS        CPUs per task, passed to sweeps as --jobs (default 1)
#   PARTITION   Slurm partition (default: the cluster's default)
#   TIME        time limit per task (default 01:00:00)
#   WAIT=1      block until the merge job has finished; exit non-zero if it failed
# A failed task can be resubmitted alone (`sbatch --array=K OUT/jobs/shard.sbatch`):
# a sweep slice continues where it stopped.
set -euo pipefail

: "${SHARDS:?set SHARDS, the number of slices}"
: "${OUT:?set OUT, the output folder (on a shared file system)}"
if [[ $# -lt 1 || ( $1 != sweep && $1 != design ) ]]; then
  echo "usage: SHARDS=N OUT=DIR $0 sweep SCENARIO --set ... | design --adversarial N ..." >&2
  exit 2
fi
if [[ -z ${ROLLSIM:-} ]]; then
  if [[ -x target/release/rollsim ]]; then ROLLSIM=$PWD/target/release/rollsim; else ROLLSIM=$(command -v rollsim); fi
fi
CPUS=${CPUS:-1}
OUT=$(mkdir -p "$OUT" && cd "$OUT" && pwd)
mkdir -p "$OUT/jobs" "$OUT/logs"

# The command line, quoted for the batch scripts.
args=$(printf ' %q' "$@")
jobs_arg=""
if [[ $1 == sweep ]]; then jobs_arg="--jobs $CPUS"; fi

cat > "$OUT/jobs/shard.sbatch" <<SBATCH
#!/usr/bin/env bash
#SBATCH --job-name=rollsim-shard
#SBATCH --cpus-per-task=$CPUS
#SBATCH --time=${TIME:-01:00:00}
#SBATCH --output=$OUT/logs/shard-%a.out
set -euo pipefail
cd $(printf '%q' "$PWD")
K=\$SLURM_ARRAY_TASK_ID
exec $(printf '%q' "$ROLLSIM")$args $jobs_arg --shard "\$K/$SHARDS" --out "$OUT/shard-\$K"
SBATCH

cat > "$OUT/jobs/merge.sbatch" <<SBATCH
#!/usr/bin/env bash
#SBATCH --job-name=rollsim-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=${TIME:-01:00:00}
#SBATCH --output=$OUT/logs/merge.out
set -euo pipefail
cd $(printf '%q' "$PWD")
exec $(printf '%q' "$ROLLSIM") merge $(for k in $(seq 1 "$SHARDS"); do printf '%q ' "$OUT/shard-$k"; done)--out "$OUT/merged"
SBATCH

part=()
if [[ -n ${PARTITION:-} ]]; then part=(--partition "$PARTITION"); fi
array=$(sbatch --parsable "${part[@]}" --array="1-$SHARDS" "$OUT/jobs/shard.sbatch")
array=${array%%;*}
echo "submitted the shards: job array $array (tasks 1-$SHARDS), logs in $OUT/logs/"
wait_arg=()
if [[ ${WAIT:-0} == 1 ]]; then wait_arg=(--wait); fi
merge=$(sbatch --parsable "${part[@]}" --dependency="afterok:$array" "${wait_arg[@]}" "$OUT/jobs/merge.sbatch")
merge=${merge%%;*}
echo "submitted the merge: job $merge (after every shard succeeded), result in $OUT/merged/"
