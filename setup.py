"""setuptools hook: the wheel carries csrc/ (the hand-written C linked into every
generated model) inside the package as flexmech_auto/_csrc, where an installed package
finds it (pipeline._csrc_dir); a checkout uses csrc/ itself.  Everything else is in
pyproject.toml."""
import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent


class BuildPyWithCSources(build_py):
    def run(self):
        super().run()
        target = Path(self.build_lib) / "flexmech_auto" / "_csrc"
        target.mkdir(parents=True, exist_ok=True)
        for source in sorted((HERE / "csrc").glob("*.[ch]")):
            shutil.copy2(source, target / source.name)


setup(cmdclass={"build_py": BuildPyWithCSources})
