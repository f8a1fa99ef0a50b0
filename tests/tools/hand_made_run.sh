# Sourced by the results-script tests: writes a hand-made run's scores.csv.
# hand_made_run RUN_DIR UPDATES_AN_EPOCH SECONDS_AN_EPOCH SUCCESS...
#   one epoch per SUCCESS (0 or 1); the score is their running sum, target updates the epoch
#   times UPDATES_AN_EPOCH (so the count read shows which epoch was read).
hand_made_run() {
  local path=$1 rate=$2 seconds=$3 epoch=0 score=0
  shift 3
  mkdir -p "$path"
  echo "epoch,test_success,score,env_steps,grad_steps,target_updates,mean_loss,epsilon,seconds" \
    > "$path/scores.csv"
  for hit in "$@"; do
    epoch=$((epoch + 1))
    score=$((score + hit))
    echo "$epoch,$hit,$score,0,0,$((epoch * rate)),0.1,0.1,$seconds" >> "$path/scores.csv"
  done
}
