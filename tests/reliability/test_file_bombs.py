"""Class 3 of issue 12: alias bombs, duplicate keys and unreadable files in every input.

The alias guard counted only mappings and lists, so a bomb of scalars ran for minutes; the
realism profile had no guard at all (452 bytes -> 1.7 GB, a MemoryError traceback) and took
duplicate keys. Every input (patch, machine description, realism profile, study) now goes
through ``analogsim.fileio``; each attack is one line, exit 2, in seconds, under a 3 GB
address-space limit."""
import os

import pytest

from .cli import EX, analogsim, small_patch

#: 9 levels of 9 aliases: 9**9 = 387 million scalars once expanded, in a few hundred bytes
SCALAR_BOMB = "".join(
    f"  l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9) if i else ', '.join(['1.0'] * 9)}]\n"
    for i in range(9))


#: few lists (10,101 once expanded, under the old guard's 200,000) of many scalars: 1e8 of them
WIDE_BOMB = ("  w0: &w0 [" + ", ".join(["1.0"] * 10000) + "]\n"
             "  w1: &w1 [" + ", ".join(["*w0"] * 100) + "]\n"
             "  w2: &w2 [" + ", ".join(["*w1"] * 100) + "]\n")


def bomb_patch(tmp_path, bomb, leaf):
    # the bomb sits in a component field (a function generator's breakpoints)
    text = (f"analogsim: 1\nmachine: pace-231r\nx-bomb:\n{bomb}"
            f"components:\n  F01: {{type: function_generator, x: *{leaf}, y: *{leaf}}}\n"
            "run: {duration: 1}\n")
    p = tmp_path / "bomb.yaml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("bomb, leaf", [(WIDE_BOMB, "w2"), (SCALAR_BOMB, "l8")])
def test_a_scalar_alias_bomb_in_a_patch_is_refused_quickly(tmp_path, bomb, leaf):
    # the wide bomb ran past 60 s before (the old guard counted only mappings and lists)
    p = bomb_patch(tmp_path, bomb, leaf)
    for cmd in (("check", p), ("run", p), ("draw", p, "-o", tmp_path / "d.svg")):
        r = analogsim(*cmd, timeout=60)
        r.one_line_error(2, "bomb.yaml", "aliases")
        assert r.seconds < 30


PROFILE_BOMB = f"realism: 1\nname: bomb\nx:\n{SCALAR_BOMB}effects: {{}}\n"


def test_a_realism_profile_bomb_is_refused_in_one_line(tmp_path):
    prof = tmp_path / "bomb.yaml"
    prof.write_text(PROFILE_BOMB)
    assert prof.stat().st_size < 1000
    r = analogsim("run", small_patch(tmp_path), "--realism", prof, timeout=60)
    r.one_line_error(2, "bomb.yaml", "aliases")


def test_duplicate_keys_in_a_profile_are_refused_with_their_line(tmp_path):
    prof = tmp_path / "dup.yaml"
    prof.write_text("realism: 1\nname: dup\nseed: 1\nseed: 2\neffects: {}\n")
    r = analogsim("run", small_patch(tmp_path), "--realism", prof)
    r.one_line_error(2, "dup.yaml:4", "duplicate key 'seed'")


@pytest.mark.parametrize("content", [b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", b"name: \xff\xfe"])
def test_binary_and_non_utf8_inputs_are_one_line(tmp_path, content):
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(content)
    for cmd in (("run", small_patch(tmp_path), "--realism", bad), ("check", bad),
                ("check", small_patch(tmp_path), "--machine", bad), ("sweep", bad)):
        r = analogsim(*cmd)
        r.one_line_error(2, "bad.yaml:")


def test_unreadable_inputs_are_one_line(tmp_path):
    folder = tmp_path / "folder.yaml"
    folder.mkdir()
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)  # reading it would wait for ever
    for f, words in ((folder, "a folder"), (fifo, "not a regular file")):
        for cmd in (("run", small_patch(tmp_path), "--realism", f), ("check", f),
                    ("check", small_patch(tmp_path), "--machine", f), ("sweep", f)):
            r = analogsim(*cmd, timeout=60)
            r.one_line_error(2, f.name, words)


def test_deep_nesting_is_refused_not_a_crash(tmp_path):
    # libyaml's composer recurses: 100,000 levels crashed the interpreter (SIGSEGV)
    deep = tmp_path / "deep.yaml"
    deep.write_text("analogsim: 1\nx: " + "[" * 100_000 + "]" * 100_000 + "\n")
    r = analogsim("check", deep)
    r.one_line_error(2, "deep.yaml:2", "nested more than")


def test_bombs_in_machine_descriptions_and_studies(tmp_path):
    mach = tmp_path / "m.yaml"
    mach.write_text(f"name: m\nextra:\n{SCALAR_BOMB}")
    r = analogsim("check", small_patch(tmp_path), "--machine", mach, timeout=60)
    r.one_line_error(2, "m.yaml", "aliases")
    study = tmp_path / "s.yaml"
    study.write_text(f"analogsim_study: 1\npatch: {EX / 'lag.yaml'}\nvary:\n  k: *l8\n"
                     f"x:\n{SCALAR_BOMB}")
    r = analogsim("sweep", study, "--out", tmp_path / "o", timeout=60)
    r.one_line_error(2, "s.yaml", "aliases")
    assert not (tmp_path / "o").exists()
