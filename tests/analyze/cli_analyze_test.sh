#!/bin/sh
# End-to-end tests of granwave analyze and granwave plot on synthetic trajectories with a
# planted front: exit codes, messages, tables that check out, nothing written on failure.
# usage: cli_analyze_test.sh GRANWAVE PYTHON3 TESTS_ANALYZE_DIR
set -u
G=$1
PY=$2
HERE=$3
T=$(mktemp -d "${TMPDIR:-/tmp}/gwana.XXXXXX")
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; fails=$((fails + 1)); }
# expect CODE NAME CMD...: run CMD, compare its exit status
expect() {
  code=$1; name=$2; shift 2
  "$@" >"$T/out" 2>"$T/err"
  rc=$?
  if [ "$rc" -eq "$code" ]; then ok "$name"; else bad "$name (exit $rc, want $code)"; cat "$T/err"; fi
}
# has_msg NAME TEXT: the last stderr mentions TEXT
has_msg() { if grep -q "$2" "$T/err"; then ok "$1"; else bad "$1 (no '$2' in: $(cat "$T/err"))"; fi; }
absent() { if [ ! -e "$2" ]; then ok "$1"; else bad "$1 ($2 exists)"; fi; }

cd "$T" || exit 1
"$PY" "$HERE/make_front_traj.py" run.xyz 40 4 3 || exit 1

# help and usage
expect 0 "analyze --help" "$G" analyze --help
for sub in profile bulk front fit model; do
  expect 0 "analyze $sub --help" "$G" analyze $sub --help
done
expect 0 "plot --help" "$G" plot --help
expect 2 "unknown subcommand" "$G" analyze nonsense
expect 2 "unknown option" "$G" analyze bulk --in run.xyz -o x.csv --bogus
expect 2 "missing -o" "$G" analyze profile --in run.xyz
expect 2 "bad --dz" "$G" analyze profile --in run.xyz --dz -1 -o x.csv
expect 2 "bad --shape" "$G" analyze front --in run.xyz --shape cubic -o x.csv
absent "no output after usage errors" x.csv

# profile: every frame's layers hold exactly N pi/6 of sphere volume
expect 0 "profile" "$G" analyze profile --in run.xyz --dz 0.5 -o profile.csv --json profile.json -q
"$PY" -c "import json; d = json.load(open('profile.json')); assert d['frames'] == 160 and d['dz'] == 0.5" \
  && ok "profile JSON" || bad "profile JSON"
"$PY" - <<'PY' && ok "profile volumes sum to N pi/6" || bad "profile volumes sum to N pi/6"
import csv, math, collections
vol = collections.defaultdict(float); cnt = collections.defaultdict(int)
for r in csv.DictReader(open("profile.csv")):
    k = (r["frame"])
    vol[k] += float(r["phi"]) * 10.0 * 8.660254 * (float(r["z_hi"]) - float(r["z_lo"]))
    cnt[k] += int(r["count"])
assert len(vol) == 160, len(vol)
for k in vol:
    assert abs(vol[k] - 1300 * math.pi / 6) < 1e-8, (k, vol[k])
    assert cnt[k] == 1300
PY
# profile: the planted densities 0.62 below the front and 0.45 above it come back, to 4
# standard errors of the per-frame means (false alarm 6e-5 a side; the errors are ~0.001)
"$PY" - <<'PY' && ok "profile recovers the planted densities" || bad "profile recovers the planted densities"
import csv, math, collections
# the planted densities, as make_front_traj.py builds each frame: nd centres uniform on
# [0.5, h], the other N - nd on [h, top]; a layer whose spheres can only come from one of
# the two ranges (centres within 0.5 of it lie inside) has that range's mean density exactly
lx, ly, n, v = 10.0, 8.660254, 1300, math.pi / 6
def planted(t):
    h = 2.0 + 0.02 * t
    nd = min(n, int(round(0.62 * lx * ly * (h - 0.5) / v)))
    top = h + (n - nd) * v / (0.45 * lx * ly)
    return h, top, nd * v / (lx * ly * (h - 0.5)), (n - nd) * v / (lx * ly * (top - h))
acc = {0: collections.defaultdict(list), 1: collections.defaultdict(list)}
for r in csv.DictReader(open("profile.csv")):
    h, top, pd, pl = planted(int(r["shake"]))
    lo, hi = float(r["z_lo"]), float(r["z_hi"])
    key = (r["frame"], pd, pl)
    if lo >= 1.0 and hi <= h - 0.5:
        acc[0][key].append(float(r["phi"]))
    elif lo >= h + 0.5 and hi <= top - 0.5:
        acc[1][key].append(float(r["phi"]))
for side, name in ((0, "dense"), (1, "loose")):
    # one value per frame (frames are independent): the deviation from the planted density
    dev = [sum(x) / len(x) - (k[1] if side == 0 else k[2]) for k, x in acc[side].items()]
    m = sum(dev) / len(dev)
    se = math.sqrt(sum((d - m) ** 2 for d in dev) / (len(dev) - 1) / len(dev))
    want = 0.62 if side == 0 else 0.45
    planted_mean = sum((k[1] if side == 0 else k[2]) for k in acc[side]) / len(dev)
    print("%s: %d frames, planted %.4f (nominal %.2f), profile - planted %.5f +- %.5f"
          % (name, len(dev), planted_mean, want, m, se))
    assert len(dev) >= 100 and se < 0.003, (len(dev), se)
    assert abs(m) < 4 * se, (m, se)            # 4 sigma: false alarm 6e-5
    assert abs(planted_mean - want) < 0.01      # the rounding of nd moves it by < 0.01
PY

# bulk with an ensemble table
expect 0 "bulk --ensemble" "$G" analyze bulk run.xyz -o bulk.csv --ensemble ens.csv --json bulk.json -q
"$PY" - <<'PY' && ok "ensemble table" || bad "ensemble table"
import csv, json
rows = list(csv.DictReader(open("ens.csv")))
assert len(rows) == 40 and all(r["count"] == "4" for r in rows)
assert all(float(r["phi_stderr"]) > 0 for r in rows)
late = sum(float(r["phiZ_mean"]) for r in rows[-10:]) / 10
assert abs(float(rows[5]["product_norm"]) - float(rows[5]["phiZ_mean"]) / late) < 1e-12
s = json.load(open("bulk.json"))
assert s["frames"] == 160 and s["n"] == 1300 and s["shakes"] == 40
PY
expect 0 "bulk --frames" "$G" analyze bulk run.xyz -o sel.csv --frames 0:5 -q
[ "$(wc -l <sel.csv)" -eq 6 ] && ok "bulk --frames keeps 5 rows" || bad "bulk --frames keeps 5 rows"

# front: planted at h = 2 + 0.02 t moving at 0.02 per shake
expect 0 "front --ensemble" "$G" analyze front run.xyz --ensemble -o fronte.csv --json fronte.json -q
"$PY" -c "import json; d = json.load(open('fronte.json')); assert d['rows'] == 40 and d['fronts_fitted'] >= 30" \
  && ok "front JSON" || bad "front JSON"
expect 0 "front per frame" "$G" analyze front run.xyz -o front.csv -q
"$PY" - <<'PY' && ok "front recovered with its errors" || bad "front recovered with its errors"
import csv
rows = [r for r in csv.DictReader(open("fronte.csv")) if r["fit_ok"] == "1"]
assert len(rows) >= 30, len(rows)
pulls = [(float(r["h"]) - (2 + 0.02 * int(r["shake"]))) / float(r["h_err"]) for r in rows]
inside = sum(abs(p) < 3 for p in pulls) / len(pulls)
assert inside > 0.9, inside
mid = [r for r in rows if int(r["shake"]) >= 100]
sp = [float(r["speed"]) for r in mid if r["speed"]]
assert abs(sum(sp) / len(sp) - 0.02) < 0.004, sum(sp) / len(sp)
PY

# fit and model
expect 0 "fit" "$G" analyze fit --in ens.csv --sigma phi_stderr -o fit.json --curve curve.csv
"$PY" -c "import json; d = json.load(open('fit.json')); assert len(d['fits']) == 2 and d['preferred']" \
  && ok "fit JSON" || bad "fit JSON"
expect 0 "model vs sim" "$G" analyze model --sim ens.csv --front fronte.csv -o model.csv --json model.json
"$PY" -c "import json; d = json.load(open('model.json')); assert d['rms_phi'] < 0.05 and d['phimax'] > d['phi0']" \
  && ok "model JSON" || bad "model JSON"
expect 0 "model --fit-speed" "$G" analyze model --sim ens.csv --fit-speed -o mf.csv --json mf.json
"$PY" -c "import json; f = json.load(open('mf.json'))['speed_fit']; assert 0 < f['error'] < f['speed']" \
  && ok "fitted speed has an error" || bad "fitted speed has an error"
expect 2 "model --fit-speed needs --sim" "$G" analyze model --phi0 0.55 --phimax 0.6 --z00 14 --fit-speed -o m3.csv
expect 0 "model phimax = phi0" "$G" analyze model --phi0 0.55 --phimax 0.55 --z00 14 --speed 0.01 -o m.csv
"$PY" -c "
import csv
for r in csv.DictReader(open('m.csv')):
    assert abs(float(r['product']) - 1) < 1e-12 and r['phi'] != ''" && ok "model finite at phimax = phi0" || bad "model finite at phimax = phi0"
expect 2 "model needs a front" "$G" analyze model --phi0 0.55 --phimax 0.6 --z00 14 -o m2.csv
# a front table with no fitted height (a bed without a resolvable step, here the planted
# step asked to be 10^6 sigma): exit 1 and nothing written; with --allow-no-front a result:
# one warning line (-q: no summary line), exit 0, the table in its normal shape with the model
# columns empty
expect 0 "front with no resolvable step" "$G" analyze front run.xyz --ensemble --min-signif 1e6 -o nofront.csv -q
expect 1 "model of a front table with no heights" "$G" analyze model --sim ens.csv --front nofront.csv -o mn.csv --json mn.json
has_msg "no-heights message names the table" "nofront.csv holds no fitted front heights"
absent "no table after a front with no heights" mn.csv
absent "no JSON after a front with no heights" mn.json
expect 0 "model --allow-no-front" "$G" analyze model --sim ens.csv --front nofront.csv -o mn.csv --json mn.json --allow-no-front -q
has_msg "--allow-no-front warns" "warning: nofront.csv holds no fitted front heights"
[ "$(wc -l <"$T/err")" -eq 1 ] && ok "--allow-no-front warns in one line" || bad "--allow-no-front warns in one line ($(cat "$T/err"))"
"$PY" - <<'PY' && ok "--allow-no-front outputs well formed" || bad "--allow-no-front outputs well formed"
import csv, json
d = json.load(open("mn.json"))
assert d["front"] is None and "no fitted front heights" in d["why"] and d["front_points"] == 0, d
assert d["rms_phi"] is None and d["product_min_model"] is None and d["product_min_sim"] > 0, d
assert json.load(open("model.json"))["front"] == "fronte.csv"
head = next(csv.reader(open("mn.csv")))
assert head == next(csv.reader(open("model.csv"))), head
rows = list(csv.DictReader(open("mn.csv")))
sim = list(csv.DictReader(open("ens.csv")))
assert len(rows) == len(sim) == 40, len(rows)
for r, s in zip(rows, sim):
    assert all(r[k] == "" for k in ("z_max", "z0", "Z", "phi", "product", "regime")), r
    assert float(r["phi_sim"]) == float(s["phi_mean"]) and r["Z_sim"] != "", r
PY
expect 0 "plot xy of a model without a front" "$G" plot xy --x shake --y phi_sim,phi --labels "sim,model" -o mn.png mn.csv mn.csv
"$PY" -c "assert open('mn.png','rb').read(8) == b'\x89PNG\r\n\x1a\n'" && ok "mn.png is a PNG" || bad "mn.png is a PNG"
expect 2 "--allow-no-front needs --front" "$G" analyze model --sim ens.csv --fit-speed --allow-no-front -o mn2.csv

# plots
expect 0 "plot phi" "$G" plot phi -o fig1.png ens.csv bulk.csv --labels "ensemble,frames"
expect 0 "plot height" "$G" plot fig2 -o fig2.png ens.csv
expect 0 "plot product" "$G" plot product -o fig3.png ens.csv
expect 0 "plot anneal" "$G" plot anneal -o fig4.png bulk.csv
"$PY" -c "
print('frame,shake,realization,A,branch,ramp,phi')
rows = [(0.05 + 0.01 * k, 'irreversible', 'up') for k in range(96)]
rows += [(1.0 - 0.01 * k, 'reversible', 'down') for k in range(96)]
rows += [(0.05 + 0.01 * k, 'reversible', 'up') for k in range(96)]
for i, (a, b, r) in enumerate(rows): print('%d,%d,0,%r,%s,%s,%r' % (i, i, a, b, r, 0.55 + 0.05 * a))" >anneal.csv
expect 0 "plot anneal, three branches" "$G" plot fig4 -o fig4b.png anneal.csv --legend bl
# plot anneal --y: any column against A by branch; a missing one is an error, not phi
sed 's/,phi$/,phi,h/; 2,$ s/$/,1.5/' anneal.csv >anneal-h.csv
expect 0 "plot anneal --y h" "$G" plot anneal --y h -o fig4h.png anneal-h.csv
expect 1 "plot anneal --y without the column" "$G" plot anneal --y nosuch -o fig4x.png anneal-h.csv
[ ! -e fig4x.png ] && ok "no PNG for a missing --y column" || bad "a PNG for a missing --y column"
expect 0 "plot xy" "$G" plot xy --x shake --y h --err h_err -o front.png fronte.csv
for f in fig1 fig2 fig3 fig4 fig4b fig4h front; do
  "$PY" -c "import sys; assert open('$f.png','rb').read(8) == b'\x89PNG\r\n\x1a\n'" && ok "$f.png is a PNG" || bad "$f.png is a PNG"
done
expect 1 "plot product needs an ensemble table" "$G" plot product -o p.png bulk.csv
has_msg "plot names the missing column" "product_norm"
absent "no figure after a failed plot" p.png
expect 2 "plot unknown kind" "$G" plot fig9 -o p.png ens.csv

# bad input: empty trajectory, unequal N in an ensemble, too few points, a non-converging fit
: >empty.xyz
expect 1 "empty trajectory" "$G" analyze bulk empty.xyz -o e.csv
has_msg "empty trajectory message" "no frames"
absent "no output for an empty trajectory" e.csv
"$PY" "$HERE/make_front_traj.py" a.xyz 3 1 1 1300 && "$PY" "$HERE/make_front_traj.py" b.xyz 3 1 2 1299
cat a.xyz b.xyz >unequal.xyz
expect 0 "unequal N without an ensemble" "$G" analyze bulk unequal.xyz -o u.csv -q
expect 1 "unequal N in an ensemble" "$G" analyze bulk unequal.xyz -o u2.csv --ensemble ue.csv -q
has_msg "unequal N message" "has 1299 spheres but earlier frames have 1300"
absent "no table after unequal N" u2.csv
absent "no ensemble after unequal N" ue.csv
head -5 ens.csv >short.csv
expect 1 "fit with too few points" "$G" analyze fit --in short.csv -o f.json
has_msg "too few points message" "needs more than 4 points"
absent "no JSON after a failed fit" f.json
"$PY" -c "
print('shake,phi_mean')
for t in range(50): print('%d,0.58' % t)" >flat.csv
expect 1 "fit of data with no relaxation" "$G" analyze fit --in flat.csv -o f.json
has_msg "non-converging fit is reported" "not determined\|did not converge"
absent "no JSON after a fit that did not converge" f.json
# --allow-no-fit: the same table is a recorded result: JSON with converged=false and each
# law's reason, empty curve columns, one warning line, exit 0
expect 0 "fit --allow-no-fit of data with no relaxation" "$G" analyze fit --in flat.csv -o f.json --curve fc.csv --allow-no-fit -q
has_msg "--allow-no-fit warns" "warning: flat.csv: no law converged"
[ "$(wc -l <"$T/err")" -eq 1 ] && ok "--allow-no-fit warns in one line" || bad "--allow-no-fit warns in one line ($(cat "$T/err"))"
"$PY" - <<'PY' && ok "--allow-no-fit JSON says converged=false and why" || bad "--allow-no-fit JSON says converged=false and why"
import csv, json
d = json.load(open("f.json"))
assert d["converged"] is False and d["preferred"] is None, d
assert [f["law"] for f in d["fits"]] == ["knight", "kww"]
assert all(f["converged"] is False and f["error"] for f in d["fits"]), d["fits"]
rows = list(csv.DictReader(open("fc.csv")))
assert len(rows) == 50 and all(r["knight"] == "" and r["kww"] == "" for r in rows)
PY
expect 0 "fit --allow-no-fit of data that fits" "$G" analyze fit --in ens.csv --sigma phi_stderr -o fit2.json --allow-no-fit
"$PY" -c "import json; d = json.load(open('fit2.json')); assert d['converged'] is True and d['preferred']" \
  && ok "--allow-no-fit changes nothing when a law converges" || bad "--allow-no-fit changes nothing when a law converges"
expect 1 "fit of a missing column" "$G" analyze fit --in ens.csv --y nope -o f.json
has_msg "missing column message" 'no column "nope"'

# product_uniform = <phi Z / (N v / (2 Lx Ly))>, by hand on two simple-cubic stacks of 64
# spheres (one per realization, shakes 0 and 1).  r0: 4 layers of 4 x 4 in a 4 x 4 box,
# Z = 2, zone [0.4, 3.6]: 3 whole periods plus two caps 0.1 deep, phi Z / (pi/3) = 1.03.
# r1: 2 layers of 4 x 8 in a 4 x 8 box, Z = 1, zone [0.2, 1.8]: one period plus two caps
# 0.3 deep, phi Z / (pi/6) = 1.12.  Mean 1.075, standard error |1.12 - 1.03| / 2 = 0.045.
"$PY" - <<'PY' >stack.xyz
for r, (ly, nl) in enumerate(((4, 4), (8, 2))):
    for t in (0, 1):
        print(64)
        print('Lattice="4 0 0 0 %d 0 0 0 10" Properties=species:S:1:pos:R:3 pbc="T T F" '
              'shake=%d realization=%d' % (ly, t, r))
        for k in range(nl):
            for i in range(4):
                for j in range(ly):
                    print("S %g %g %g" % (i + 0.5, j + 0.5, k + 0.5))
PY
expect 0 "bulk --ensemble of two stacks" "$G" analyze bulk stack.xyz -o stack.csv --ensemble stack-ens.csv --late 1 -q
"$PY" - <<'PY' && ok "product_uniform of the stacks by hand" || bad "product_uniform of the stacks by hand"
import csv
rows = list(csv.DictReader(open("stack-ens.csv")))
assert len(rows) == 2, rows
for r in rows:
    assert abs(float(r["product_uniform"]) - 1.075) < 1e-12, r["product_uniform"]
    assert abs(float(r["product_uniform_stderr"]) - 0.045) < 1e-12, r["product_uniform_stderr"]
PY
"$PY" - <<'PY' && ok "product_uniform of the planted front is phiZ_mean over N v / (2 Lx Ly)" || bad "product_uniform of the planted front"
import csv, math
u = 1300 * math.pi / 6 / (2 * 10.0 * 8.660254)
for r in csv.DictReader(open("ens.csv")):
    assert abs(float(r["product_uniform"]) - float(r["phiZ_mean"]) / u) < 1e-12
    assert abs(float(r["product_uniform_stderr"]) - float(r["phiZ_stderr"]) / u) < 1e-12
PY

echo "$fails failure(s)"
[ "$fails" -eq 0 ]
