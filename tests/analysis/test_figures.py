"""The figures stay readable at any team size: past ten pairs or cables the team's spread is
drawn instead of a line each, no legend has more than ten entries, and Fig. 10 keeps J1 and
J2 on their own axes with their units."""

import matplotlib.pyplot as plt
import pytest

from tetherlift.analysis.figures import FIGURES, plot_cost
from tetherlift.contracts import CostTerm
from tetherlift.scenarios.generate import random_scenario
from tetherlift.scenarios.mission import fly
from tetherlift.studies.sweep import apply_settings


@pytest.fixture(scope="module", params=[4, 64])
def flown(request):
    scenario = random_scenario(3, team_class="field", uav_count=request.param)
    scenario = apply_settings(scenario, ["duration=5", "hold=1"])
    return scenario, fly(scenario).log


def test_no_figure_draws_a_line_per_pair_or_a_long_legend(flown):
    scenario, log = flown
    n = log.uav_pos.shape[1]
    for name, plot in FIGURES.items():
        fig = plot(log, scenario)
        for ax in fig.axes:
            legend = ax.get_legend()
            if legend is not None:
                assert len(legend.get_texts()) <= 10, name
        if name in ("fig8_distances.png", "fig9_tensions.png"):
            lines = sum(len(ax.get_lines()) for ax in fig.axes)
            assert lines <= 22, (name, n, lines)  # one solid and one dashed each
        plt.close(fig)


def test_fig10_puts_j1_and_j2_on_their_own_axes_with_units(flown):
    scenario, log = flown
    fig = plot_cost(log, scenario)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["J1 [N^2]", "J2 [m^2/s]"]
    plt.close(fig)


def test_plan_views_say_their_colours_times_and_keep_the_legend_off_the_drawing(flown):
    scenario, log = flown
    for name in ("fig6_formation.png", "fig7_polygon.png"):
        fig = FIGURES[name](log, scenario)
        fig.canvas.draw()
        plan, bar = fig.axes  # the plan view and its colour bar
        assert bar.get_ylabel().startswith("time [s]")
        legend = plan.get_legend().get_window_extent()
        assert legend.y1 < plan.get_window_extent().y0  # below the axes, covering nothing
        plt.close(fig)


def test_fig9_draws_the_truth_wide_and_pale_under_the_estimate(flown):
    scenario, log = flown
    if log.uav_pos.shape[1] > 10:
        pytest.skip("past ten cables the team's spread is drawn")
    fig = FIGURES["fig9_tensions.png"](log, scenario)
    lines = fig.axes[0].get_lines()
    true, estimate = lines[0::2], lines[1::2]
    pairs = zip(true, estimate, strict=True)  # each truth drawn first, then its estimate
    assert all(t.get_linewidth() > 2 * e.get_linewidth() and t.get_alpha() < 1 for t, e in pairs)
    plt.close(fig)


def test_fig10_leaves_out_a_term_the_planner_does_not_report(flown):
    scenario, log = flown
    log.cost[:, CostTerm.J2_SPACING] = 0.0  # as a planner with no spacing term logs it
    fig = plot_cost(log, scenario)
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert "J2, spacing" not in labels and "J2, target" in labels
    notes = [t.get_text() for t in fig.axes[1].texts]
    assert any(note.startswith("zero throughout") and "spacing" in note for note in notes)
    plt.close(fig)
