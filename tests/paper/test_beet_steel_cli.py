"""CLI of the beet–steel experiments: beetdem run, calibrate, tolerance-report."""

import json

import pytest

from beetdem.cli import build_parser, main

pytestmark = pytest.mark.paper


def test_run_drop_sphere_json_rebounds_to_the_release_height(capsys):
    assert main(["run", "drop", "--shape", "sphere", "--radius-mm", "41.64", "--restitution", "1",
                 "--height-mm", "400", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["params"]["height"] == pytest.approx(0.4)
    assert out["params"]["radius"] == pytest.approx(0.04164)
    assert out["mean"]["rebound_height"] == pytest.approx(0.4, rel=0.005)


def test_omitted_options_are_the_paper_values():
    from beetdem.cli.run import make_params

    parser = build_parser()
    drop, _ = make_params(parser.parse_args(["run", "drop"]))
    assert (drop.height, drop.restitution, drop.static_friction, drop.rolling_friction) == (0.45, 0.508, 0.757, 0.099)
    slide, _ = make_params(parser.parse_args(["run", "slide"]))
    assert (slide.restitution, slide.rolling_friction, slide.plate_side) == (0.517, 0.0, 0.3)
    roll, _ = make_params(parser.parse_args(["run", "roll"]))
    assert (roll.restitution, roll.static_friction, roll.start_distance) == (0.517, 0.757, 0.3)


def test_drop_only_options_are_refused_for_other_experiments(capsys):
    assert main(["run", "slide", "--height-mm", "300"]) == 2
    assert "apply to 'drop' only" in capsys.readouterr().err


def test_a_bad_value_is_a_one_line_error(capsys):
    assert main(["run", "drop", "--restitution", "1.5"]) == 2
    assert "restitution" in capsys.readouterr().err


def test_calibrate_offers_the_beet_steel_pipeline():
    from beetdem.cli.calibrate import PIPELINES

    args = build_parser().parse_args(["calibrate", "beet-steel", "--jobs", "2"])
    assert args.pipeline == "beet-steel" and args.jobs == 2
    assert "beet-steel" in PIPELINES


def test_tolerance_report_is_a_report_with_exit_code_0(capsys):
    assert main(["tolerance-report"]) == 0
    out = capsys.readouterr().out
    assert "table3_sliding_angles" in out and "reason:" in out
