"""A study's intermediate files: damaged ones are named with the command that rebuilds them,
and a full disk leaves one line and no partial file."""

import os
import subprocess

import numpy as np
import pytest
from sloshopt.study.records import StudyFileError, read_population, read_predictions, read_verdicts, save_npz, write_csv


def test_truncated_npz_names_the_file_and_the_rebuild(tmp_path):
    good = tmp_path / "survivors.npz"
    save_npz(good, ids=np.array(["a", "b"]), F=np.ones((2, 2)))
    assert list(read_population(good)["ids"]) == ["a", "b"]
    bad = tmp_path / "gen004" / "survivors.npz"
    bad.parent.mkdir()
    bad.write_bytes(good.read_bytes()[:100])
    with pytest.raises(StudyFileError) as err:
        read_population(bad)
    text = str(err.value)
    assert str(bad) in text and f"--forcerun {bad}" in text and "\n" not in text


@pytest.mark.parametrize(
    "content, reader",
    [
        ("id,status,H1,H2,units,message\ng0-i0,ok,abc,1,rad,\n", read_verdicts),
        ("id,status\ng0-i0,ok\n", read_verdicts),
        (
            "id,candidate,reason,model,n_train,pred_H1,pred_H2,std_log_H1,std_log_H2\nx,y,exploit,gp,3,zz,1,1,1\n",
            read_predictions,
        ),
        (b"\x00\xff\xfe\x01", read_verdicts),
    ],
)
def test_garbage_csv_names_the_file(tmp_path, content, reader):
    path = tmp_path / "verdicts.csv"
    (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
    with pytest.raises(StudyFileError, match=str(path).replace(".", r"\.") + ": cannot be read"):
        reader(path)


def test_missing_file_is_named(tmp_path):
    with pytest.raises(StudyFileError, match="nope.npz: cannot be read"):
        read_population(tmp_path / "nope.npz")


@pytest.fixture
def full_disk(tmp_path):
    """A 64 KiB tmpfs (root only: CI and the developers' machines run as root)."""
    mnt = tmp_path / "small"
    mnt.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs to fill needs root")
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mnt)], check=True)
    try:
        yield mnt
    finally:
        subprocess.run(["umount", str(mnt)], check=True)


def test_full_disk_gives_one_line_and_leaves_nothing(full_disk):
    big = np.zeros((4, 4, 4097))  # 512 KiB
    with pytest.raises(StudyFileError) as err:
        save_npz(full_disk / "population.npz", samples=big)
    assert "population.npz: cannot write" in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(StudyFileError):
        write_csv(full_disk / "verdicts.csv", ["a"], ([str(k) * 100] for k in range(2000)))
    assert list(full_disk.iterdir()) == []
