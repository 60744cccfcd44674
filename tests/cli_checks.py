"""The bad-input check shared by the command-line tests: exit 2 and one line."""

from drake_kitting.cli import main


def expect_exit_2(capsys, argv, *needles) -> str:
    """main(argv) returns 2 and prints one ``error:`` line naming every needle, without a
    traceback; the line is returned."""
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith("error: "), line
    for needle in needles:
        assert str(needle) in line, line
    return line
