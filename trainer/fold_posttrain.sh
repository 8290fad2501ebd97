#!/usr/bin/env bash
# One leave-one-source-out fold of post-training, end to end and resumable:
# GRPO and RFT from the fold's pre-trained checkpoint (the same number of
# iterations, parts and samples each, run side by side on the two cores),
# then trainer.evaluate of the start and both results, held out (300 parts
# of SRC, train + val) and in source (300 validation parts of the others),
# and the side-by-side report with bootstrap intervals.
#
#   bash trainer/fold_posttrain.sh SRC [ITERS] [COMB_WEIGHT]
#
# METHODS="grpo" (default "grpo rft") runs only those post-training methods
# (one core each); the report then has only their rows.
#
# Needs out/loso_SRC/ckpt_best.pt (trainer/results/loso.md has its
# pre-training command) and build/bench/engine_runner. A step whose output
# exists is skipped, so a stopped run continues where it stopped (the
# post-training runs resume from their ckpt_last.pt).
set -euo pipefail
cd "$(dirname "$0")/.."
SRC=$1
ITERS=${2:-150}
COMB=${3:-0.5}
METHODS=${METHODS:-grpo rft}
INIT=out/loso_${SRC}/ckpt_best.pt
export PYTHONPATH=.
others=$(echo 0ad megaglest nexuiz openclonk quaternius supertuxkart ufoai | tr ' ' '\n' | grep -vx "$SRC" | paste -sd, -)
mkdir -p out/eval
for m in $METHODS; do
  out=out/pt_${SRC}_${m}
  if [[ ! -f $out/done ]]; then
    resume=""; [[ -f $out/ckpt_last.pt ]] && resume="--resume"
    ( /usr/bin/python3 -m trainer.posttrain --init "$INIT" --out "$out" --method $m --holdout-source "$SRC" \
        --comb-weight "$COMB" --max-iters "$ITERS" --minutes 600 $resume > "$out.nohup" 2>&1 && touch "$out/done" ) &
  fi
done
wait
ev() {  # name ckpt
  for split in ho in; do
    j=out/eval/${SRC}_$1_$split.json
    [[ -f $j ]] && continue
    if [[ $split == ho ]]; then sel="--sources $SRC --pool all --tune-exclude $SRC"; else sel="--sources $others --pool val --tune-exclude $SRC"; fi
    /usr/bin/python3 -m trainer.evaluate --ckpt "$2" --run-dir "$(dirname "$2")" --n 300 --seed 1 --group-stop 1 \
      --eos-bias 1.5 --methods greedy,union --no-nll $sel --out "${j%.json}.md" --json "$j.tmp" > "${j%.json}.log" 2>&1
    mv "$j.tmp" "$j"
  done
}
ev base "$INIT" &
set -- $METHODS
ev "$1" out/pt_${SRC}_$1/ckpt_best.pt &
wait
shift
for m in "$@"; do ev "$m" out/pt_${SRC}_$m/ckpt_best.pt; done
R=trainer/results/posttrain-${SRC}.md
mkdir -p trainer/results
{
  echo "# Post-training, ${SRC} held out"
  echo
  echo "Made by \`METHODS=\"${METHODS}\" bash trainer/fold_posttrain.sh ${SRC} ${ITERS} ${COMB}\` on $(date -u +%Y-%m-%d), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), one torch thread per run."
  echo
} > "$R"
runs() { echo "base=out/eval/${SRC}_base_$1.json"; for m in $METHODS; do echo "$m=out/eval/${SRC}_${m}_$1.json"; done; }
/usr/bin/python3 -m trainer.posttrain_report --title "${SRC} held out" --out "$R" $(runs ho) > /dev/null
/usr/bin/python3 -m trainer.posttrain_report --title "in source (the other six)" --out "$R" $(runs in) > /dev/null
echo "wrote $R"
