#!/usr/bin/env bash
# Every data / learning verb of the roachlab CLI on its main path and its main error, as a lab user
# runs them (tiny data sets, a few epochs, one short run). Asserts:
#   collect         writes a data set of the asked rollouts x steps; an unknown terrain exits 2
#   import-lab      reads the real lab logs (every row); a truncated CSV is an error naming file
#                   and line, and writes nothing
#   train           trains on the imported real logs; its model beats constant velocity at k = 5 in
#                   position on those logs (evaluate-model; the data it was trained on, so this
#                   checks the pipeline, not generalisation); an image model on a data set
#                   without features exits 2
#   evaluate-model  prints the k = 5 and k = 10 tables with both baselines; a truncated model file
#                   is an error that says so; --k, --per-terrain and --json give every terrain's
#                   figures at the asked horizons, xy and 3-D position both named
#   model options   train --frame heading --rollout-steps --patience --keep-best, --terrain
#                   (and an unknown one), an unwritable --out refused before training, no "nan"
#                   without validation; import-lab --terrain, --force to overwrite, --images
#                   (photo features; the image model then trains on the real logs)
#   terrain         fit: a pipeline on the lab photos, leave-one-out accuracy printed and saved;
#                   classify: a photo with it, nearest centroid and 1-NN with distances
#   follow          the MPC with a model trained on collected data and the differential drive
#                   each print a finite cost, and --plot writes a PNG; mppi without --model exits 2
#   ensembles       train --members 3 writes an ensemble file; evaluate-model and follow (mean with
#                   the uncertainty critic, per-candidate) take it; the uncertainty critic without
#                   an ensemble, --bootstrap without --members, too many members and a
#                   truncated ensemble file are clear errors
#   record          refuses a folder that already holds a data set unless --append (exit 2),
#                   before touching DDS
#   experiments     an unknown --only exits 2 (its main path is experiments.smoke_suite)
#   dataset recover rows a killed recorder left after the committed ones are cut off and the set
#                   loads; a file cut into its committed rows is refused
#   security        roles, governance and permissions print; an unknown role, a bad domain range
#                   and an empty subject exit 2; deploy/security issues and verifies a bundle,
#                   refuses to issue before init and finds a permissions document of another lab;
#                   --security with a missing folder exits 2, with an incomplete bundle names the
#                   missing files
# usage: cli_verbs_test.sh <roachlab> <lab_logs_dir>
set -euo pipefail
roachlab=$1 logs=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fails=0
pass() { echo "ok: $*"; }
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect_error <exit code> <text in stderr> <command...>
expect_error() {
  local want=$1 text=$2
  shift 2
  local rc=0
  "$roachlab" "$@" >"$work/out.txt" 2>"$work/err.txt" || rc=$?
  if [ "$rc" -ne "$want" ]; then
    fail "roachlab $* exited $rc, expected $want: $(head -c 300 "$work/err.txt")"
  elif ! grep -q -- "$text" "$work/err.txt"; then
    fail "roachlab $*: stderr lacks '$text': $(head -c 300 "$work/err.txt")"
  else
    pass "roachlab $* -> exit $rc, '$(head -n 1 "$work/err.txt" | cut -c1-100)'"
  fi
}

# rows_of <dataset>: the row count from meta.json
rows_of() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]+'/meta.json'))['rows'])" "$1"; }

# ---- collect
"$roachlab" collect --rollouts 8 --steps 20 --seed 3 --out sim >collect.txt
rows=$(rows_of sim)
if [ "$rows" -eq 160 ]; then pass "collect: 8 x 20 rows"; else fail "collect wrote $rows rows, not 160"; fi
expect_error 2 "unknown terrain 'lava'" collect --terrain lava --out lava

# ---- import-lab
"$roachlab" import-lab --logs "$logs" --out real >import.txt
csv_rows=0
for t in carpet styrofoam gravel turf; do
  csv_rows=$((csv_rows + $(tail -n +2 "$logs/$t.csv" | wc -l)))
done
rows=$(rows_of real)
if [ "$rows" -gt 30000 ] && [ "$rows" -le "$csv_rows" ]; then
  pass "import-lab: $rows rows of $csv_rows CSV lines (step 0 rows hold no transition)"
else
  fail "import-lab wrote $rows rows from $csv_rows CSV lines"
fi
mkdir badlogs
cp "$logs"/*.csv badlogs/
head -c 100000 "$logs/carpet.csv" >badlogs/carpet.csv
expect_error 1 "carpet.csv:[0-9]*: .*columns" import-lab --logs badlogs --out bad
[ ! -e bad/meta.json ] && pass "import-lab: nothing written from bad logs" ||
  fail "import-lab left bad/meta.json behind"

# ---- train + evaluate-model on the real logs
"$roachlab" train --data real --out real.model --epochs 3 --seed 1 >train.txt
"$roachlab" evaluate-model --data real --model real.model >eval.txt
# The k = 5 table's position column (3rd cell) for the constant-velocity baseline and the model.
k5() { awk -v row="$1" '/^\| k = 5 \|/ {t=1; next} /^k = 10/ {t=0} t && index($0, "| " row " |") == 1 {split($0, c, "|"); gsub(/ /, "", c[4]); print c[4]}' eval.txt; }
cv=$(k5 "constant velocity")
model=$(k5 "real")
if [ -n "$cv" ] && [ -n "$model" ] && awk -v m="$model" -v c="$cv" 'BEGIN {exit !(m < c)}'; then
  pass "evaluate-model: k = 5 position error $model m < constant velocity $cv m"
else
  fail "evaluate-model: model '$model' vs constant velocity '$cv' (k = 5 position)"
  cat eval.txt
fi
grep -q "^| no change |" eval.txt && grep -q "^k = 10" eval.txt &&
  pass "evaluate-model: both baselines and k = 10" || fail "evaluate-model: tables incomplete"
expect_error 2 "needs a data set with terrain features" train --data sim --model image --out img.model

# ---- model options (issue 17): frame, multi-step loss, early stopping, terrain filter, --out
"$roachlab" train --data real --out opt.model --epochs 6 --frame heading --rollout-steps 3 \
  --validation 0.2 --patience 2 --keep-best >opt.txt
if grep -q "heading frame, 3-step loss" opt.txt && grep -q "kept epoch\|6 epochs" opt.txt; then
  pass "train --frame heading --rollout-steps 3 --patience 2 --keep-best: $(tail -n 1 opt.txt | cut -c1-90)"
else
  fail "train with the model options: $(tail -n 2 opt.txt)"
fi
"$roachlab" evaluate-model --data real --model opt.model --k 2,7 --per-terrain --json opt.json >opt_eval.txt
if python3 - opt.json <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
groups = [g["group"] for g in d["groups"]]
assert groups == ["all", "carpet", "styrofoam", "gravel", "turf"], groups
for g in d["groups"]:
    names = [e["name"] for e in g["evaluations"]]
    assert names == ["no change", "constant velocity", "opt"], names
    for e in g["evaluations"]:
        assert [h["k"] for h in e["horizons"]] == [2, 7]
        for h in e["horizons"]:
            assert h["starts"] > 0 and 0 < h["position_xy"] <= h["position_3d"], h
model = d["groups"][0]["evaluations"][2]["horizons"][1]
cv = d["groups"][0]["evaluations"][1]["horizons"][1]
assert model["position_xy"] < cv["position_xy"], (model, cv)
PY
then
  pass "evaluate-model --k 2,7 --per-terrain --json: every terrain, both horizons, xy <= 3-D, model < constant velocity"
else
  fail "evaluate-model --json: $(head -c 300 opt.json)"
fi
grep -q "heading frame" opt_eval.txt && grep -q "^turf, k = 7" opt_eval.txt &&
  pass "evaluate-model names the frame and prints per-terrain tables" ||
  fail "evaluate-model output: $(head -n 3 opt_eval.txt)"
"$roachlab" train --data real --terrain turf --out turf.model --epochs 1 --validation 0 >turf.txt
turf_samples=$(sed -n 's/.*, \([0-9]*\) training.*/\1/p' turf.txt)
all_samples=$(sed -n 's/.*, \([0-9]*\) training.*/\1/p' opt.txt)
if [ -n "$turf_samples" ] && [ "$turf_samples" -gt 1000 ] && [ "$turf_samples" -lt 12000 ]; then
  pass "train --terrain turf: $turf_samples training samples"
else
  fail "train --terrain turf: '$turf_samples' samples: $(tail -n 1 turf.txt)"
fi
if grep -qi "nan" turf.txt; then fail "train --validation 0 printed nan: $(grep -i nan turf.txt | head -n 1)"; else pass "train --validation 0: no nan"; fi
expect_error 2 "terrain 'lava' is not in this data set" train --data real --terrain lava --out x.model
expect_error 2 "does not exist" train --data real --out nowhere/x.model
! grep -q epoch "$work/out.txt" && pass "train: an unwritable --out is refused before training" ||
  fail "train trained before refusing --out"
expect_error 2 "need a validation split" train --data real --out x.model --patience 3 --validation 0
expect_error 2 "already holds a data set: --force" import-lab --logs "$logs" --out real
"$roachlab" import-lab --logs "$logs" --out turf_only --terrain turf >import_turf.txt
turf_rows=$(rows_of turf_only)
if [ "$turf_rows" -gt 5000 ] && [ "$turf_rows" -lt 12000 ]; then
  pass "import-lab --terrain turf: $turf_rows rows"
else
  fail "import-lab --terrain turf wrote $turf_rows rows"
fi
"$roachlab" import-lab --logs "$logs" --out turf_only --terrain turf --force >/dev/null &&
  pass "import-lab --force overwrites" || fail "import-lab --force failed"
# --images: the lab photos give every rollout terrain features; the image model trains on them
"$roachlab" import-lab --logs "$logs" --out real_img --terrain turf --terrain carpet \
  --images "$logs/images" --pipeline-out pipe.cfg >import_img.txt
if grep -q "features: texture/1+proj5, 6 values" import_img.txt && [ -s pipe.cfg ] &&
  "$roachlab" train --data real_img --model image --out img_real.model --epochs 1 >train_img.txt; then
  pass "import-lab --images: features attached, pipeline saved, train --model image runs"
else
  fail "import-lab --images / train --model image: $(tail -n 2 import_img.txt train_img.txt 2>/dev/null)"
fi
expect_error 1 "photo folder nowhere does not exist" import-lab --logs "$logs" --out x_img --images nowhere

# ---- terrain: fit a pipeline on the lab photos, classify a photo with it
"$roachlab" terrain fit --photos "$logs/images" --out terrain.cfg >terrain_fit.txt
acc=$(sed -n 's/^leave-one-out nearest centroid: .*(\([0-9]*\)%)$/\1/p' terrain_fit.txt)
if [ -n "$acc" ] && [ "$acc" -ge 80 ] && grep -q "^leave-one-out 1-NN" terrain_fit.txt && [ -s terrain.cfg ]; then
  pass "terrain fit: leave-one-out nearest centroid $acc% on the lab photos, pipeline saved"
else
  fail "terrain fit: $(head -n 3 terrain_fit.txt)"
fi
"$roachlab" terrain classify --pipeline terrain.cfg --photos "$logs/images" "$logs/images/gravel_images_4.jpg" >terrain_cls.txt
grep -q "nearest centroid gravel" terrain_cls.txt && grep -q " turf [0-9.]*$" terrain_cls.txt &&
  pass "terrain classify: a gravel photo is gravel, distances to every terrain printed" ||
  fail "terrain classify: $(cat terrain_cls.txt)"
expect_error 2 "nope.cfg" terrain classify --pipeline nope.cfg "$logs/images/gravel_images_4.jpg"
head -c 5000 real.model >trunc.model
expect_error 1 "truncated" evaluate-model --data real --model trunc.model

# ---- follow
"$roachlab" train --data sim --out sim.model --epochs 2 >/dev/null
for planner in mppi diff; do
  args=(follow --planner "$planner" --path straight --max-steps 60)
  [ "$planner" = mppi ] && args+=(--model sim.model --samples 50 --plot follow.png)
  "$roachlab" "${args[@]}" >"follow_$planner.txt"
  cost=$(sed -n 's/.*: cost \([-0-9.e+]*\) +\/-.*/\1/p' "follow_$planner.txt")
  # The paper's cost is negative when progress outweighs the errors (a good run): finite is what
  # is checked here; how good the following is, the experiments and planner tests judge.
  if [ -n "$cost" ] && awk -v c="$cost" 'BEGIN {exit !(c == c + 0 && c > -1e6 && c < 1e6)}'; then
    pass "follow --planner $planner: cost $cost"
  else
    fail "follow --planner $planner printed no finite cost: $(tail -n 2 "follow_$planner.txt")"
  fi
done
if [ -s follow.png ] && [ "$(head -c 4 follow.png | tail -c 3)" = PNG ]; then
  pass "follow --plot wrote a PNG"
else
  fail "follow --plot wrote no PNG"
fi
expect_error 2 "needs --model" follow --planner mppi

# ---- ensembles (issue 17): train --members writes one ensemble file; evaluate-model and follow
# take it (the mean; per-candidate; mean with the uncertainty critic)
"$roachlab" train --data sim --out ens.model --epochs 2 --members 3 --bootstrap >ens.txt
if grep -q "ensemble of 3 (world frame, 1-step loss, bootstrapped)" ens.txt &&
  [ "$(head -c 8 ens.model)" = RLENSMBL ] && [ "$(grep -c '^member [0-9]:' ens.txt)" -eq 3 ]; then
  pass "train --members 3 --bootstrap: $(tail -n 1 ens.txt | cut -c1-90)"
else
  fail "train --members 3: $(tail -n 3 ens.txt)"
fi
"$roachlab" evaluate-model --data sim --model ens.model --k 5 >ens_eval.txt
grep -q "ensemble of 3" ens_eval.txt && grep -q "^| ens |" ens_eval.txt &&
  pass "evaluate-model reads an ensemble: $(head -n 1 ens_eval.txt)" ||
  fail "evaluate-model on an ensemble: $(head -n 4 ens_eval.txt)"
for mode in mean per-candidate; do
  extra=()
  [ "$mode" = mean ] && extra=(--w-uncertainty 5)
  "$roachlab" follow --planner rs --model ens.model --path straight --max-steps 40 --samples 50 \
    --ensemble-mode "$mode" "${extra[@]}" >ens_follow.txt
  cost=$(sed -n 's/.*: cost \([-0-9.e+]*\) +\/-.*/\1/p' ens_follow.txt)
  if [ -n "$cost" ] && grep -q "ensemble of 3 ($mode)" ens_follow.txt; then
    pass "follow with an ensemble, $mode ${extra[*]}: cost $cost"
  else
    fail "follow with an ensemble, $mode: $(head -n 2 ens_follow.txt; tail -n 1 ens_follow.txt)"
  fi
done
expect_error 2 "needs a model that measures its spread" follow --planner rs --model sim.model \
  --w-uncertainty 1 --max-steps 5
expect_error 2 "is for ensembles" train --data sim --out x.model --bootstrap
expect_error 2 "members" train --data sim --out x.model --members 65
head -c 3000 ens.model >ens_trunc.model
expect_error 1 "truncated" evaluate-model --data sim --model ens_trunc.model

# ---- record, experiments
expect_error 2 "already holds a data set: --append" record --out sim --rollouts 1
expect_error 2 "bogus" experiments --only bogus

# ---- dataset recover: a recorder killed mid-rollout leaves uncommitted rows after the committed
# ones (here 1000 bytes of a partial rollout); recover cuts them off and the set loads again. A
# file cut short into its committed rows is refused: recover never invents data.
cp -r sim cut
tail -c 1000 sim/steps.npy >>cut/steps.npy
if "$roachlab" evaluate-model --data cut --model sim.model >/dev/null 2>&1; then
  fail "a steps.npy with a partial rollout appended loads without recover"
fi
"$roachlab" dataset recover cut >recover.txt
rows=$(rows_of cut)
if [ "$rows" -eq 160 ] && [ "$(stat -c %s cut/steps.npy)" -eq "$(stat -c %s sim/steps.npy)" ] &&
  "$roachlab" evaluate-model --data cut --model sim.model >/dev/null; then
  pass "dataset recover: back to the 160 committed rows and the data set loads"
else
  fail "dataset recover left $rows rows: $(cat recover.txt)"
fi
cp -r sim short
truncate -s $(($(stat -c %s sim/steps.npy) - 1000)) short/steps.npy
expect_error 1 "committed rows are lost" dataset recover short

# ---- security
sec_tool="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/deploy/security"
"$roachlab" security roles >roles.txt
if grep -q '^planner: ' roles.txt && grep -q '^monitor: ' roles.txt; then
  pass "security roles lists the planner and monitor roles"
else
  fail "security roles: $(head -c 300 roles.txt)"
fi
"$roachlab" security governance --domains 7 >gov.xml
if grep -q '<id>7</id>' gov.xml; then
  pass "security governance --domains 7 covers domain 7"
else
  fail "security governance --domains 7"
fi
expect_error 2 "unknown security role 'root'" security permissions --role root --subject CN=x
expect_error 2 "not within 0-232" security governance --domains 9-3
expect_error 2 "subject name" security permissions --role planner --subject ""
rc=0
bash "$sec_tool" issue lab planner@t --role planner --roachlab "$roachlab" >/dev/null 2>err.txt || rc=$?
if [ "$rc" = 2 ] && grep -q "has no CAs" err.txt; then
  pass "deploy/security issue before init -> exit 2"
else
  fail "deploy/security issue before init: exit $rc, $(cat err.txt)"
fi
for l in lab other; do
  bash "$sec_tool" init "$l" --roachlab "$roachlab" >/dev/null
  bash "$sec_tool" issue "$l" planner@t --role planner --roachlab "$roachlab" >/dev/null
done
bash "$sec_tool" verify lab/identities/planner@t >verify.txt 2>&1 || true
if grep -q "CN=planner@t,O=roachlab" verify.txt; then
  pass "deploy/security verify: the bundle's chain and signatures hold"
else
  fail "deploy/security verify of a fresh bundle"
fi
cp other/identities/planner@t/permissions.p7s lab/identities/planner@t/permissions.p7s
rc=0
bash "$sec_tool" verify lab/identities/planner@t >/dev/null 2>err.txt || rc=$?
if [ "$rc" = 2 ] && grep -q "permissions.p7s is not signed by" err.txt; then
  pass "deploy/security verify finds another lab's permissions document"
else
  fail "deploy/security verify of a foreign document: exit $rc, $(cat err.txt)"
fi
expect_error 2 "does not exist" --security nowhere status --wait-ms 100
mkdir -p halfbundle
cp other/identities/planner@t/cert.pem halfbundle/
expect_error 1 "lacks readable identity_ca.pem, key.pem" --security halfbundle status --wait-ms 100

if [ "$fails" -ne 0 ]; then
  echo "$fails check(s) failed"
  exit 1
fi
echo "PASS: every CLI verb's main path and main error"
