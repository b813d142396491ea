#!/usr/bin/env python3
"""docs_as_is.py must reject external references and run-log residue, and accept what is normal."""
import pathlib
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from checklib import Checks  # noqa: E402

checks = Checks(sys.argv[1])
expect = checks.expect


def run(tree):
    return checks.run("docs_as_is.py", tree)


with tempfile.TemporaryDirectory() as d:
    t = pathlib.Path(d)
    (t / "docs").mkdir()
    (t / "host").mkdir()
    readme, doc, hpp, cml = t / "README.md", t / "docs/x.md", t / "host/x.hpp", t / "host/CMakeLists.txt"
    readme.write_text("# x\n")
    clean_doc = ("# Page\n\nThe loop runs at 1 kHz; p99 12.3 us. Frames `123#DEADBEEF`, `0x1017`, key "
                 "`677269706b69742d6465762d6b657921`. Ratio 3:1. Method: Huebner et al. (references.md).\n")
    clean_hpp = ('// Pure decode, no clocks. Test vector 0x29B1; SipHash key 000102030405060708090a0b0c0d0e0f.\n'
                 'const char* kHelp = "candump line (1436509052.249713) can0 123#0011";\n'
                 'const char* kFrame = "123#00";\nconst char* kKey = "0123456789abcdef";\n')
    clean_cml = 'target_compile_definitions(t PRIVATE P="${PROJECT_SOURCE_DIR}/../shared/data/bunny.ply")\n'
    doc.write_text(clean_doc)
    hpp.write_text(clean_hpp)
    cml.write_text(clean_cml)
    r = run(t)
    expect("clean tree passes", r.returncode == 0, r.stderr)

    cases = [
        (doc, "Box decomposition (DESIGN 8A).\n", "design-doc"),
        (doc, "See DESIGN.md section 4.\n", "design-doc"),
        (doc, "Facts: ../shared/reference/can-protocols.md.\n", "external-path"),
        (doc, "Vision (issue 6, host side).\n", "issue-number"),
        (hpp, "// Reference table (can-protocols.md section 8).\nint x;\n", "external-doc"),
        (doc, "Fixed in #13.\n", "issue-number"),
        (doc, "As in the source report.\n", "source-report"),
        (doc, "Rise and reshape (`7effaf2`).\n", "commit-hash"),
        (doc, "Built from commit 3770881.\n", "commit-hash"),
        (doc, "Single runs (15:30 UTC).\n", "time-of-day"),
        (doc, "On the tree of 15:30 the box held.\n", "time-of-day"),
        (doc, "Figures (2026-12-13).\n", "date"),
        (doc, "| loop | 2026-12-13T13:05:52Z |\n", "date"),
        (hpp, "// Outcome of the last grasp (section 5 of DESIGN).\nint x;\n", "design-doc"),
        (hpp, "// Host side of exploration (issue 7).\nint x;\n", "issue-number"),
        (hpp, "/* wind-up fixed in `3770881` */\nint x;\n", "commit-hash"),
        (hpp, 'auto* c = app.add_subcommand("decompose", "Box decomposition (DESIGN 8A)");\n', "design-doc"),
        (hpp, 'const char* h = "see ../shared/reference/x.md";\n', "external-path"),
        (cml, "# grasp hypotheses (DESIGN 8B)\n", "design-doc"),
        (readme, "Measured at 13:30 UTC.\n", "time-of-day"),
    ]
    for path, text, rule in cases:
        path.write_text(text)
        r = run(t)
        expect(f"rejects [{rule}] in {path.name}: {text.strip()}", r.returncode == 1 and f"[{rule}]" in r.stderr,
               r.stderr)
        doc.write_text(clean_doc)
        hpp.write_text(clean_hpp)
        cml.write_text(clean_cml)
        readme.write_text("# x\n")

sys.exit(checks.finish())
