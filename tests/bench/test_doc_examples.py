"""``bench docs``: the command examples of README.md and docs/*.md are the commands' real output.

The drift test runs every block not marked ``(long)`` (busload, creep, --help-level commands: a few seconds
in all) and fails when the committed block is no longer what the command prints, comparing words exactly and
numbers to within one unit of their last digit (:func:`bench.doc_examples.text_differences`).
"""
from __future__ import annotations

import contextlib
import io
from pathlib import Path

import pytest

from bench.cli import main
from bench.doc_examples import (DocExampleError, default_files, find_examples, render, run_bench, stale_examples,
                                text_differences)

ROOT = Path(__file__).resolve().parents[2]
BUSLOAD = "<!-- output: bench busload -->\n```\nstale\n```\n"
LONG = "<!-- output (long): bench run --duration 1 -->\n```\nkept as it is\n```\n"


def bench(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def test_committed_examples_are_what_the_commands_print():
    files = default_files(ROOT)
    quick = [e for f in files for e in find_examples(f.read_text(encoding="utf-8"), str(f)) if not e.long]
    assert len(quick) >= 3, "the README and docs should show at least three checked examples"
    assert stale_examples(files, quick=True) == [], "run `bench docs` (or `bench docs --quick`)"


def test_render_replaces_the_marked_block_with_the_real_output_and_keeps_the_rest():
    text = "# title\n\n```\nnot marked\n```\n" + BUSLOAD + LONG
    fresh = render(text, quick=True)
    _, busload, _ = bench("busload")
    assert f"```\n$ bench busload\n{busload.rstrip()}\n```\n" in fresh
    assert fresh.startswith("# title\n\n```\nnot marked\n```\n")
    assert fresh.endswith(LONG)                       # quick: the (long) block is not run
    assert "stale" not in fresh


def test_commands_of_one_block_share_a_fresh_working_directory():
    seen = []

    def runner(argv):
        """Runs ``bench synth`` for real, and records the working directory each command saw."""
        seen.append(Path.cwd())
        return run_bench(argv)

    text = ("<!-- output: bench synth --effects creepage_offset --speeds 5,30 --seed 1 --out d.csv ; "
            "bench run --list-scenarios -->\n```\n```\n")
    fresh = render(text, runner=runner)
    assert "$ bench synth --effects creepage_offset --speeds 5,30 --seed 1 --out d.csv\nwrote d.csv" in fresh
    assert "\n$ bench run --list-scenarios\nadhesion-patch-v1 " in fresh
    assert len(seen) == 2 and seen[0] == seen[1] != Path.cwd()
    assert not seen[0].exists()                       # the temporary directory is gone, d.csv with it


@pytest.mark.parametrize("text, expected", [
    ("x\n<!-- output: bench busload -->\nno fence\n", "<t>:2: expected a fenced block"),
    ("<!-- output: bench busload -->\n```\nnever closed\n", "<t>:1: the block after the output marker has no closing"),
    ("<!-- output: ls -l -->\n```\n```\n", "<t>:1: expected a command starting with 'bench', got 'ls -l'"),
    ("<!-- output: bench creep --law nope -->\n```\n```\n", "<t>:1: `bench creep --law nope` exited with 1: error:"),
    ("<!-- figure: a.png -->\n![a](a.png)\n", "<t>:1: a figure marker needs an output marker's block above it"),
    (BUSLOAD + "<!-- figure: a.png -->\nno image\n", "<t>:5: expected an image line ![...](PATH) after the figure"),
])
def test_bad_markers_and_failing_commands_are_refused_naming_file_and_line(text, expected):
    with pytest.raises(DocExampleError) as err:
        render(text, "<t>")
    assert str(err.value).startswith(expected)


FIGURE_PAGE = ("<!-- output: bench conditions plot Wet --out wet.png -->\n```\n```\n\nThe curves:\n\n"
               "<!-- figure: wet.png -->\n![wet](figures/wet.png)\n")


def test_a_figure_the_commands_draw_is_copied_beside_the_page(tmp_path, monkeypatch):
    (tmp_path / "docs").mkdir()
    page = tmp_path / "docs" / "page.md"
    page.write_text(FIGURE_PAGE, encoding="utf-8")
    assert find_examples(FIGURE_PAGE)[0].figures == (("wet.png", "figures/wet.png"),)
    monkeypatch.chdir(tmp_path)                       # a relative path, as `bench docs docs/page.md` gets it
    code, out, _ = bench("docs", "docs/page.md")
    assert code == 0 and "updated docs/page.md" in out
    assert (tmp_path / "docs" / "figures" / "wet.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in (tmp_path / "docs" / "figures").iterdir()) == ["wet.png"]   # no partial file
    assert "$ bench conditions plot Wet --out wet.png" in page.read_text(encoding="utf-8")


def test_a_figure_the_commands_did_not_write_is_refused_and_the_old_one_kept(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(FIGURE_PAGE.replace("<!-- figure: wet.png", "<!-- figure: dry.png"), encoding="utf-8")
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "wet.png").write_bytes(b"old")
    with pytest.raises(DocExampleError, match=r"page.md:1: the block's commands wrote no file matching dry.png"):
        render(page.read_text(encoding="utf-8"), str(page), figure_dir=tmp_path)
    assert (tmp_path / "figures" / "wet.png").read_bytes() == b"old"


def test_a_figure_marker_may_name_its_file_by_a_pattern_that_matches_one_file(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(FIGURE_PAGE.replace("<!-- figure: wet.png", "<!-- figure: w*.png"), encoding="utf-8")
    render(page.read_text(encoding="utf-8"), str(page), figure_dir=tmp_path)
    assert (tmp_path / "figures" / "wet.png").read_bytes()[:4] == b"\x89PNG"
    two = FIGURE_PAGE.replace("--out wet.png -->", "--out wet.png ; bench conditions plot Dry --out wild.png -->")
    with pytest.raises(DocExampleError, match=r"wrote 2 files matching w\*.png .*expected exactly one"):
        render(two.replace("<!-- figure: wet.png", "<!-- figure: w*.png"), str(page), figure_dir=tmp_path)


def test_check_names_each_stale_block_and_exits_1(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("intro\n" + BUSLOAD, encoding="utf-8")
    code, out, _ = bench("docs", "--check", str(page))
    assert code == 1
    assert f"stale: {page}:2 `bench busload`: text differs near:" in out
    assert page.read_text(encoding="utf-8") == "intro\n" + BUSLOAD            # --check writes nothing
    assert bench("docs", str(page))[0] == 0
    assert bench("docs", "--check", str(page))[:2] == (0, "0 stale block(s) in 1 file(s)\n")


def test_a_missing_file_is_one_line_error(tmp_path):
    code, _, err = bench("docs", str(tmp_path / "nope.md"))
    assert code == 1 and err == f"error: {tmp_path / 'nope.md'}: no such file\n"


def test_comparison_catches_a_moved_number_and_changed_words():
    text = "The peak is 0.298 at 5 m/s and Θ = 214 K."
    assert text_differences(text, text.replace("0.298", "0.299")) == []          # one unit: rounding
    assert text_differences(text, text.replace("0.298", "0.300")) == ["number 0.298 is now 0.300"]
    assert text_differences(text, text.replace("214", "216")) == ["number 214 is now 216"]
    assert text_differences(text, text.replace("peak", "top"))
