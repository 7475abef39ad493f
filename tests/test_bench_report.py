"""The figures table of ``nwn bench`` judges each figure against its own target only."""

from nwn.bench.engine import format_figures


def test_only_the_default_step_is_judged_against_the_closed_loop_target() -> None:
    table = format_figures({"closed_loop_rtf_2ms": 17.0, "closed_loop_rtf_cpu_2ms": 17.5,
                            "closed_loop_rtf_2ms_generated": 21.0, "closed_loop_rtf_cpu_2ms_generated": 21.5,
                            "closed_loop_rtf_1ms": 11.0, "closed_loop_rtf_cpu_1ms": 11.2,
                            "cli_overhead_s": 0.9})
    lines = table.splitlines()[1:]
    assert len(lines) == 7
    assert any("closed loop 2ms physics (x real time, wall)" in x and x.endswith("NOT met") for x in lines)
    assert any("2ms physics, generated kernels (x real time, CPU)" in x and x.endswith(" met")
               and not x.endswith("NOT met") for x in lines)
    assert all(x.endswith("(no target)") for x in lines if "1ms" in x)
    assert any("CLI overhead" in x and x.endswith(" met") for x in lines)
