"""The README's scene file and commands run as written."""

import re
import shlex
from pathlib import Path

import pytest

from cfcore.scene_file import scene_from_toml
from verification.driver.cli import main

README = (Path(__file__).resolve().parent.parent / "README.md").read_text()


def test_readme_scene_file_loads():
    block = re.search(r"```toml\n(.*?)```", README, re.S).group(1)
    scene = scene_from_toml(block)
    assert scene.id == "my-plate" and scene.material.tau == 5.0
    assert scene.sources[0].path[1].until == 2.0 and scene.time.outputs == (0.5, 1.0, 2.0)


COMMANDS = [line.split("python -m verification", 1)[1].split("#")[0].strip()
            for line in re.search(r"## Running one scene\n\n```sh\n(.*?)```", README, re.S)
            .group(1).replace("\\\n", " ").splitlines()
            if "python -m verification" in line]


@pytest.mark.parametrize("command", COMMANDS)
def test_readme_commands_run(command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = shlex.split(command)
    if argv[0] == "run" and "--resolution" not in argv:
        argv += ["--resolution", "20"]  # the README's default resolutions, made CI-sized
    assert main(argv) == 0, command
