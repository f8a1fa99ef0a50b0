#!/usr/bin/env bash
# The external task's faults (docs/PROTOCOL.md, "Faults"): each is one line on stderr naming the
# program and what went wrong, a non-zero exit, and nothing lost. A program unusable from its
# hello on is refused while the flags are read (exit 2, no run folder made); one that fails in a
# run ends it (exit 1) with the last checkpoint and scores.csv as they were, and --resume with a
# working program continues. Usage: external_faults_test.sh SIM FAKE_ENV DIR
set -euo pipefail
sim=$1
fake=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
flags=(--steps-per-epoch 300 --replay-start 100 --eps-decay-steps 600 --quiet)

expect() {  # expect CODE REGEX command...: the exit code and a one-line stderr matching REGEX
  local want=$1 regex=$2
  shift 2
  set +e
  "$@" > "$dir/out.txt" 2> "$dir/err.txt"
  local code=$?
  set -e
  [ "$code" -eq "$want" ] || { echo "exit $code, expected $want: $*"; cat "$dir/err.txt"; exit 1; }
  [ "$(wc -l < "$dir/err.txt")" -eq 1 ] || { echo "not one line: $*"; cat "$dir/err.txt"; exit 1; }
  grep -Eq -- "$regex" "$dir/err.txt" || { echo "stderr does not match $regex:"; cat "$dir/err.txt"; exit 1; }
}

# Refused from the hello: exit 2, no run folder.
refused() {  # refused REGEX ENV_CMD [more flags]
  local regex=$1 cmd=$2
  shift 2
  expect 2 "$regex" "$sim" train --task external --env-cmd "$cmd" "${flags[@]}" --epochs 1 "$@" \
    --out "$dir/refused"
  [ ! -e "$dir/refused" ] || { echo "a refused run made its folder"; exit 1; }
}
refused "--env-cmd external program '/nonexistent/simulator': cannot start it: No such file" \
  "/nonexistent/simulator --size 5"
refused "external program 'sh': hello: .*exited with status 3" "sh -c 'exit 3'"
refused "external program 'sleep': hello: sent no reply within 0.500 s" "sleep 30" --env-timeout 0.5
refused "its reply to hello begins 68 65 6c 6c" "$fake --text"
refused "its frames are 64x64x1, rlshape takes 84x84x1" "$fake --frame 64"
refused "--env-cmd '' names no program" ""
refused "quote ' at character 10 that is never closed" "fake --x 'y"
refused "has no teacher .*--demos FOLDER" "$fake --no-teacher"
expect 2 "external program '.*fake_env' has no teacher .*--demos FOLDER" \
  "$sim" record --task external --env-cmd "$fake --no-teacher" --out "$dir/demos"
[ ! -e "$dir/demos" ] || { echo "a refused record made its folder"; exit 1; }

# A hello that changes between the first question and the run's start.
echo 0 > "$dir/count"
expect 1 "hello: its hello changed since it was first asked: 5 actions" \
  "$sim" train --task external --env-cmd "$fake --grow $dir/count" "${flags[@]}" --epochs 1 \
  --out "$dir/grow"
[ ! -e "$dir/grow/checkpoint" ] || { echo "a run whose start failed wrote a checkpoint"; exit 1; }

# Failing inside a run: one good epoch, then resumed on a program that fails at its 50th step.
"$sim" train --task external --env-cmd "$fake" "${flags[@]}" --epochs 1 --out "$dir/run"
cp "$dir/run/checkpoint" "$dir/checkpoint.1"
cp "$dir/run/scores.csv" "$dir/scores.1"
failing() {  # failing REGEX FAULT_FLAGS
  local regex=$1 fault=$2
  expect 1 "$regex" "$sim" train --out "$dir/run" --resume --epochs 2 --env-timeout 1 \
    --env-cmd "$fake $fault" --quiet
  cmp "$dir/run/checkpoint" "$dir/checkpoint.1" || { echo "$fault: the checkpoint changed"; exit 1; }
  cmp "$dir/run/scores.csv" "$dir/scores.1" || { echo "$fault: scores.csv changed"; exit 1; }
}
prefix="rlshape-sim train: epoch 2: external program '.*fake_env': step"
failing "$prefix .*exited with status 3 after 0 of the 4 bytes of its reply; checkpoint of the epoch before kept" "--exit-at 50"
failing "$prefix .*sent no reply within 1.000 s \\(0 of 4 bytes came; --env-timeout\\)" "--hang-at 50"
failing "$prefix .*exited with status 0 after 3530 of the 7064 bytes" "--short-at 50"
failing "$prefix .*its reply to step begins 09 00 00 00" "--garbage-at 50"
failing "$prefix .*reward nan .*not a finite number" "--nan-at 50"
# A2C on a program that fails: the same line, exit 1, its checkpoint and scores kept.
"$sim" train --algo a2c --task external --env-cmd "$fake" --actors 2 --steps-per-epoch 100 \
  --p-epochs 2 --epochs 1 --quiet --out "$dir/a2c"
cp "$dir/a2c/checkpoint" "$dir/a2c-checkpoint.1"
cp "$dir/a2c/scores.csv" "$dir/a2c-scores.1"
expect 1 "$prefix .*reward nan .*not a finite number; checkpoint of the epoch before kept" \
  "$sim" train --out "$dir/a2c" --resume --epochs 2 --env-cmd "$fake --nan-at 50" --quiet
cmp "$dir/a2c/checkpoint" "$dir/a2c-checkpoint.1" || { echo "a2c: the checkpoint changed"; exit 1; }
cmp "$dir/a2c/scores.csv" "$dir/a2c-scores.1" || { echo "a2c: scores.csv changed"; exit 1; }
ps -o pid,args -u "$(id -u)" | grep -v grep | grep -q "fake_env --hang-at" &&
  { echo "the hung program was left running"; exit 1; }
# --resume on a program that works continues the run as if nothing had happened.
"$sim" train --out "$dir/run" --resume --epochs 2 --quiet
"$sim" train --task external --env-cmd "$fake" "${flags[@]}" --epochs 2 --out "$dir/straight"
cmp "$dir/run/checkpoint" "$dir/straight/checkpoint" || { echo "the resumed run differs"; exit 1; }

# Without save/restore, a run stopped mid-episode restarts that episode and says so.
"$sim" train --task external --env-cmd "$fake --no-save" --steps-per-epoch 1000 --replay-start 100 \
  --shaping off --epochs 2 --quiet --out "$dir/nosave" &
pid=$!
for _ in $(seq 1 300); do
  [ -f "$dir/nosave/scores.csv" ] && [ "$(wc -l < "$dir/nosave/scores.csv")" -ge 1 ] && break
  sleep 0.1
done
sleep 1
kill -INT "$pid"
set +e
wait "$pid"
code=$?
set -e
[ "$code" -eq 130 ] || { echo "expected 130 after SIGINT, got $code"; exit 1; }
"$sim" train --out "$dir/nosave" --resume --quiet
grep -q '"episode_restarted_on_resume": true' "$dir/nosave/summary.json" ||
  { echo "the summary does not say the episode restarted"; cat "$dir/nosave/summary.json"; exit 1; }
[ "$(wc -l < "$dir/nosave/scores.csv")" -eq 3 ] || { echo "expected 2 epochs"; exit 1; }
echo "external faults: ok"
