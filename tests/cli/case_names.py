"""Every case runs from its name alone: `retinaflaps -case NAME -max_steps 10`
(1 rank, -run_strict_options, no other option) for every case -help lists,
with the case's documented defaults (Case::DefaultOptions, docs/OPTIONS.md
"Cases"). Each run must end with status 0, summary.json "completed", the case
named, 10 steps taken, and its options_used.txt must hold each of a few of the
case's defaults (the ones its case file used to state). `-case NAME -help`
must show them as the values the case runs with."""
import os
import re
import subprocess

import rftest

a = rftest.parse_args()
F = rftest.Failures()
h = subprocess.run([a.app, "-help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=rftest.ENV, text=True)
names = re.findall(r"^==== case '(\w+)'", h.stdout, re.M)
F.check(h.returncode == 0 and len(names) >= 5, "-help lists %d cases: %s" % (len(names), ", ".join(names)))
# A few defaults of each case (from its former case file): option -> value in options_used.txt and in -help.
EXPECT = {
    "retina": {"-dt": "5.2e-4", "-buckle_height": "0.08333333333333333", "-periods": "15",
               "-pressure_pc_hypre_boomeramg_coarsen_type": "HMIS"},
    "taylor_green": {"-reynolds": "100", "-grid_refine": "4", "-run_cfl_target": "0.2"},
    "stokes_layer": {"-dt": "2.5e-4", "-alpha_deg": "8"},
    "cantilever": {"-flap_gamma": "0.0516", "-flap_points": "120", "-dt": "0.002"},
    "hanging_chain": {"-flap_gamma": "1e-3", "-chain_angle_deg": "18", "-dt": "0.001"},
}
F.check(sorted(names) == sorted(EXPECT), "the cases checked here are the cases -help lists")


def same(x, y):
    """-help prints numbers in PETSc's format, to 6 significant digits (1.25e-4
    as 0.000125, 1/12 as 0.0833333): compared as numbers to that precision."""
    try:
        return abs(float(x) - float(y)) <= 5e-6 * abs(float(y))
    except (TypeError, ValueError):
        return x == y


for name in names:
    status, out, d = rftest.run(a, name, ["-case", name, "-max_steps", "10"], expect_ok=False)
    s = rftest.summary(d) if os.path.exists(os.path.join(d, "summary.json")) else {}
    used = {}
    if os.path.exists(os.path.join(d, "options_used.txt")):
        for line in open(os.path.join(d, "options_used.txt")):
            w = line.split()
            if len(w) == 2 and w[0].startswith("-"):
                used[w[0]] = w[1]
    want = EXPECT.get(name, {})
    wrong = {k: used.get(k) for k, v in want.items() if used.get(k) != v}
    ok = (status == 0 and s.get("status") == "completed" and s.get("case") == name
          and s.get("final", {}).get("step") == 10 and not wrong)
    F.check(ok, "-case %s -max_steps 10: status %d, summary %s, case %s, steps %s; defaults not as documented: %s"
            % (name, status, s.get("status"), s.get("case"), s.get("final", {}).get("step"), wrong or "none"))
    if status != 0:
        print(out[-1500:])
    hh = subprocess.run([a.app, "-case", name, "-help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                        env=rftest.ENV, text=True).stdout
    shown = {}
    for k, v in want.items():
        m = re.search(r"^\s*%s <(?:now )?([^ :>]+)" % re.escape(k), hh, re.M)
        shown[k] = m.group(1) if m else None
    bad = {k: shown[k] for k, v in want.items() if not same(shown[k], v)}
    F.check(not bad, "-case %s -help shows the case's defaults as the values it runs with (differing: %s)"
            % (name, bad or "none"))
F.exit()
