"""The generated blocks of a page (abs_cosim.apps.pages): what every generator (the FMU READMEs, the studies,
the benchmarks) and the report read and rewrite between ``<!-- name:begin -->`` and ``<!-- name:end -->``."""

from __future__ import annotations

import re

import pytest

from abs_cosim.apps import readme as docs
from abs_cosim.apps.pages import blocks, map_blocks, markers, read_block, replace_block, write_block

PAGE = ("# Title\n\nprose 1\n\n<!-- a:begin -->\nold a\n<!-- a:end -->\n\nprose 2\n"
        "<!-- b.c-d+e:begin -->\nold b\n<!-- b.c-d+e:end -->\ntail")


def test_markers():
    assert markers("step-accuracy") == ("<!-- step-accuracy:begin -->", "<!-- step-accuracy:end -->")


def test_replace_block_changes_that_block_only_byte_for_byte():
    assert replace_block(PAGE, "a", "new a\n| x |\n") == (
        "# Title\n\nprose 1\n\n<!-- a:begin -->\nnew a\n| x |\n<!-- a:end -->\n\nprose 2\n"
        "<!-- b.c-d+e:begin -->\nold b\n<!-- b.c-d+e:end -->\ntail")
    # what a generator writes is what the next run reads back, and rewriting it again changes nothing
    once = replace_block(PAGE, "b.c-d+e", "new b\n")
    assert read_block(once, "b.c-d+e") == "\nnew b\n"
    assert replace_block(once, "b.c-d+e", "new b\n") == once


def test_read_block_is_the_text_between_the_markers():
    assert read_block(PAGE, "a") == "\nold a\n"
    assert blocks(PAGE) == {"a": "\nold a\n", "b.c-d+e": "\nold b\n"}


@pytest.mark.parametrize("text", ["no markers at all", "<!-- a:begin -->\nunclosed", "<!-- a:end --> only the end",
                                  "<!-- ab:begin -->\nanother block\n<!-- ab:end -->"])
def test_a_missing_marker_names_the_block_and_the_page(text):
    message = "docs/x.md lacks the <!-- a:begin --> ... <!-- a:end --> block"
    with pytest.raises(ValueError, match=re.escape(message)):
        replace_block(text, "a", "body\n", source="docs/x.md")
    with pytest.raises(ValueError, match=r"docs/x\.md lacks the <!-- a:begin -->"):
        read_block(text, "a", source="docs/x.md")


def test_append_adds_a_missing_block_after_a_blank_line():
    assert replace_block("# B\n\ntext\n\n", "new", "body\n", append=True) == (
        "# B\n\ntext\n\n<!-- new:begin -->\nbody\n<!-- new:end -->\n")
    assert replace_block(PAGE, "a", "x\n", append=True) == replace_block(PAGE, "a", "x\n")  # present: replaced


def test_map_blocks_keeps_markers_and_prose():
    assert map_blocks(PAGE, lambda name, body: body) == PAGE
    changed = map_blocks(PAGE, lambda name, body: body.upper() if name == "a" else body)
    assert changed == PAGE.replace("old a", "OLD A")


def test_write_block_rewrites_the_file(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(PAGE)
    assert write_block(page, "a", "x\n") == page.read_text() == replace_block(PAGE, "a", "x\n")
    with pytest.raises(ValueError, match=f"{page} lacks the <!-- z:begin -->"):
        write_block(page, "z", "x\n")
    missing = tmp_path / "new.md"
    write_block(missing, "z", "x\n", append=True)
    assert missing.read_text() == "\n\n<!-- z:begin -->\nx\n<!-- z:end -->\n"


def test_an_fmu_readme_without_its_block_names_the_readme():
    with pytest.raises(ValueError, match=r"QuarterCar/README\.md lacks the <!-- variables:begin --> \.\.\. "
                                         r"<!-- variables:end --> block"):
        docs.render("QuarterCar", "# QuarterCar\n\nno table here\n")
