"""The dense page's sensor-scan sentences say what the numbers say (one branch per outcome)."""
from granflow.reproduction.dense_report import _momentum_balance, _scan_note

LAMS = [0.3, 1.2, 4.8, 19.0]


def test_one_shape_and_one_impact_count_rules_out_the_pair():
    text = _scan_note([1.42, 1.45], [1.40, 1.47], LAMS, [1.01, 1.02])
    assert "one single-impulse shape" in text and "none gives the thesis's pair" in text


def test_more_impacts_on_the_crystal_side_rules_out_the_pair():
    text = _scan_note([1.42, 1.45], [1.40, 1.47], LAMS, [1.14, 1.15])
    assert "here it takes more, so no sensor gives it" in text


def test_four_times_fewer_impacts_on_top_would_give_the_pair():
    assert "gives the thesis's pair" in _scan_note([1.4], [1.4], LAMS, [0.2])
    assert "still short of" in _scan_note([1.4], [1.4], LAMS, [0.5])


def test_different_single_impulse_shapes_are_named():
    text = _scan_note([1.0, 1.1], [1.8, 2.0], LAMS, [1.0])
    assert "differ in shape" in text and "one single-impulse shape" not in text


def test_momentum_balance_sentence_quotes_both_ratios():
    text = _momentum_balance({"wall_stress_top_star": 4.64, "wall_stress_bottom_star": 4.65},
                             (4.65, 3.6))
    assert "bottom / top = 1" in text and "the thesis's 0.77" in text
