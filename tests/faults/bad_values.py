"""Values that gave wrong results or a crash, refused on 2 ranks with one
error line (status 1) and no output directory: integers beyond 32 or 64 bits,
a time step that overflows the steps per period, probes that are not finite
or outside the domain or too many, options-file lines and command-line
arguments without their dash (the file's line number named), a grid larger
than the machine's memory (refused before allocating). Many probes within
the limit are accepted."""
import os
import re

import faultlib as fl
import rftest

a = rftest.parse_args()
F = rftest.Failures()
bad_file = os.path.join(a.workdir, "no_dash.opts")
with open(bad_file, "w") as f:
    f.write("# a case file\n-max_steps 4\nio_field_interval 10\n")
md_file = os.path.join(a.workdir, "markdown.opts")
with open(md_file, "w") as f:
    f.write("## Options\n\n| option | value |\n|---|---|\n")
cases = [
    ("max_steps_64bit", ["-max_steps", "99999999999"], r"-max_steps 99999999999 is out of range"),
    ("max_steps_beyond_64bit", ["-max_steps", "99999999999999999999999"], r"out of the range of a 64-bit integer"),
    ("interval_32bit", ["-io_checkpoint_interval", "3000000000"], r"-io_checkpoint_interval 3000000000 is out of range"),
    ("grid_nx_real", ["-grid_nx", "2.5"], r"-grid_nx 2.5 is not an integer"),
    ("dt_tiny", ["-dt", "1e-12"], r"-dt 1e-12 gives .* time steps per period .* at most 1e\+08"),
    ("probe_nan", ["-probes", "nan,1"], r"-probes: point 1 .* is not finite"),
    ("probe_inf", ["-probes", "1,1,inf,1"], r"-probes: point 2 .* is not finite"),
    ("probe_outside_x", ["-probes", "7,1"], r"-probes: point 1 .* lies outside the domain"),
    ("probe_outside_y", ["-probes", "1,-0.5"], r"-probes: point 1 .* lies outside the domain"),
    ("probes_too_many", ["-probes", ",".join(["1,1"] * 10001)], r"at most 10000 points"),
    ("file_line_without_dash", ["-options_file", bad_file],
     r"the options file '%s', line 3: 'io_field_interval 10' is not an option" % re.escape(bad_file)),
    ("file_markdown", ["-options_file", md_file], r"line 3: '\| option \| value \|' is not an option"),
    ("argument_without_dash", ["max_steps", "5"], r"the argument 'max_steps' on the command line .* -max_steps"),
    ("grid_beyond_memory", ["-grid_nx", "2000000000"], r"needs an estimated .* GB of memory .* this machine has"),
]
for name, opts, pattern in cases:
    out = os.path.join(a.workdir, name)
    cmd = fl.command(a, ["-max_steps", "4"] + opts, out)
    if name == "argument_without_dash":  # after every option (a positional word is otherwise a value)
        cmd = fl.command(a, ["-max_steps", "4"], out) + opts
    status, text = fl.run(a, [], out, cmd=cmd)
    err = fl.errors(text)
    F.check(status == 1 and len(err) == 1 and re.search(pattern, err[0]) is not None and not os.path.exists(out),
            "%s: status %s, one line matching /%s/, no directory: %s" % (name, status, pattern[:40],
                                                                         [e[:200] for e in err]))
# 300 probes are accepted and written
pts = ",".join("%g,%g" % (0.02 * k, 0.5 + 0.001 * k) for k in range(300))
out = os.path.join(a.workdir, "many_probes")
status, text = fl.run(a, ["-max_steps", "4", "-probes", pts], out)
header = open(out + "/probes.csv").readline().strip().split(",") if status == 0 else []
F.check(status == 0 and len(header) == 601, "300 probes: status %s, probes.csv with %d columns" % (status, len(header)))
F.exit()
