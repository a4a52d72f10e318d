"""Loading the C++ extensions: a lock left behind by a killed process does not hang the next run."""

from __future__ import annotations

from torch.utils import cpp_extension

from mute_slam import native


def test_a_lock_left_by_a_killed_load_does_not_block_the_next(tmp_path, monkeypatch):
    monkeypatch.setenv("MUTE_SLAM_CACHE", str(tmp_path))
    monkeypatch.setattr(native, "_loaded", {})
    source = tmp_path / "tiny.cpp"
    source.write_text("// an extension\n")
    build = native.cache_dir(source)
    build.mkdir(parents=True)
    (build / "lock").write_text("")  # torch's lock file, as a process killed while loading leaves it
    seen = []

    def load(**kwargs):  # torch would wait for the lock file to go, forever
        seen.append((build / "lock").exists())
        return "module"

    monkeypatch.setattr(cpp_extension, "load", load)
    assert native.load_extension(source) == "module"
    assert seen == [False]


def test_build_all_visits_every_extension_and_says_why_one_is_not_built(monkeypatch, capsys):
    monkeypatch.setenv("MUTE_SLAM_NO_CPP", "1")
    names = {p.name for p in native.sources()}
    assert names == {"hash_grid_cpu.cpp", "lazy_adam_cpu.cpp", "raycast_cpu.cpp"}
    assert set(native.build_all().values()) == {"disabled by MUTE_SLAM_NO_CPP"}
    assert native.main() == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 3 and all("not built (disabled by MUTE_SLAM_NO_CPP)" in line for line in lines)
