"""Vibration reports: figures a vibration engineer reads, and the HTML page around them.

``rotorcm report BAG -o DIR`` calls :func:`make_report`; ``rotorcm sweep --plot`` calls
:func:`plot_bifurcation`. Figures are matplotlib ``Figure`` objects on the Agg canvas
(pyplot is never imported).
"""

from __future__ import annotations

from rotorcm.apps.report.bifurcation import BifurcationData, load_bifurcation, plot_bifurcation
from rotorcm.apps.report.build import Probe, Report, ReportOptions, make_report

__all__ = ["BifurcationData", "Probe", "Report", "ReportOptions", "load_bifurcation",
           "make_report", "plot_bifurcation"]
