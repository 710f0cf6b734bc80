"""The figures stay readable at any team size: past ten pairs or cables the team's spread is
drawn instead of a line each, no legend has more than ten entries, and Fig. 10 keeps J1 and
J2 on their own axes with their units."""

import matplotlib.pyplot as plt
import pytest

from tetherlift.analysis.figures import FIGURES, plot_cost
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
