"""Shared helpers of the check self-tests: run a tools/check script on a tree, count failed expectations."""
import pathlib
import subprocess
import sys


class Checks:
    def __init__(self, root):
        self.root = pathlib.Path(root).resolve()
        self.failures = 0

    def run(self, script, tree):
        return subprocess.run([sys.executable, str(self.root / "tools/check" / script), str(tree)],
                              capture_output=True, text=True)

    def expect(self, name, cond, detail=""):
        print(("ok   " if cond else "FAIL ") + name + (f": {detail}" if detail and not cond else ""))
        self.failures += 0 if cond else 1

    def finish(self):
        print(f"{self.failures} failed")
        return 1 if self.failures else 0
