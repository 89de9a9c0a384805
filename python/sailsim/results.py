"""Run results: the folder sail_run writes (timeseries.csv, summary.json, states.h5)."""

import json
import os

import numpy as np

__all__ = ["RunResult", "read_run"]


class RunResult:
    """One controller's run: the time series by column name and the summary.

    ``result["att_error_deg"]`` is a NumPy array (one value per output sample), ``result.time``
    the sample times [s], ``result.columns`` the column names (units in the names: ``_deg``,
    ``_m_s``, ``_N``, ...; see docs/scenarios.md), ``result.summary`` the summary.json content
    as a dict, ``result.status`` its status ('completed', 'interrupted' or 'failed').
    ``result.to_pandas()`` gives a DataFrame indexed by time (needs pandas); the file itself is
    a plain CSV (one header row, no comment lines: ``pandas.read_csv`` reads it as it is).
    ``result.comments``: what the columns mean (summary.json, "timeseries": "notes").
    ``summary["settling_time_s"]`` is None (and ``summary["settled"]`` False) for a run still
    more than 1 deg off at its end.
    """

    def __init__(self, columns, data, summary, directory=None, comments=()):
        self.columns = list(columns)
        self._data = np.asarray(data, dtype=float).reshape(-1, len(self.columns))
        self._data.setflags(write=False)
        self._index = {c: i for i, c in enumerate(self.columns)}
        self.summary = summary
        self.directory = directory
        self.comments = list(comments)

    @property
    def time(self):
        """[s] sample times."""
        return self["time_s"]

    @property
    def status(self):
        return self.summary.get("status")

    @property
    def data(self):
        """(samples, columns) read-only array of every column."""
        return self._data

    def __getitem__(self, name):
        try:
            return self._data[:, self._index[name]]
        except KeyError:
            raise KeyError("no column %r; columns are %s" % (name, ", ".join(self.columns))) from None

    def __contains__(self, name):
        return name in self._index

    def __len__(self):
        return self._data.shape[0]

    def keys(self):
        return list(self.columns)

    def to_pandas(self):
        """The time series as a pandas DataFrame indexed by time_s (ImportError without pandas)."""
        import pandas as pd

        df = pd.DataFrame(np.array(self._data), columns=self.columns)
        return df.set_index("time_s")

    def __repr__(self):
        return "<sailsim.RunResult %s/%s: %s, %d samples, %d columns>" % (
            self.summary.get("scenario"), self.summary.get("controller"), self.status,
            len(self), len(self.columns))


def _read_csv(path):
    comments, header = [], None
    with open(path, "r", encoding="utf-8") as f:
        for line in f:
            if line.startswith("#"):
                comments.append(line[1:].strip())
                continue
            header = line.strip().split(",")
            break
        if header is None:
            raise ValueError("%s: no header line (an empty or truncated time series)" % path)
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    if data.size and data.shape[1] != len(header):
        raise ValueError("%s: %d columns in the data, %d in the header" % (path, data.shape[1], len(header)))
    return header, data.reshape(-1, len(header)), comments


def read_run(directory, _series_optional=False):
    """Loads a run folder written by sail_run (or sailsim.run): ``<out>/<controller>/``.

    Reads timeseries.csv and summary.json; raises OSError if either is missing and ValueError
    for malformed content (naming the file).
    """
    directory = os.fspath(directory)
    csv = os.path.join(directory, "timeseries.csv")
    summ = os.path.join(directory, "summary.json")
    for p in (summ, csv):
        if p == csv and _series_optional and not os.path.isfile(p):
            # a run that failed before its first sample: the summary says why
            return RunResult(["time_s"], np.zeros((0, 1)), summary, directory=directory)
        if not os.path.isfile(p):
            raise FileNotFoundError(2, "%s: not a run folder (missing %s)" % (directory, os.path.basename(p)), p)
        if p == summ:
            with open(summ, "r", encoding="utf-8") as f:
                try:
                    summary = json.load(f)
                except json.JSONDecodeError as e:
                    raise ValueError("%s: not valid JSON: %s" % (summ, e)) from None
    header, data, comments = _read_csv(csv)
    # timeseries.csv has no comment lines (a plain pandas.read_csv reads it); what they said
    # is in summary.json. Files of earlier versions still have them.
    comments = comments or list(summary.get("timeseries", {}).get("notes", []))
    return RunResult(header, data, summary, directory=directory, comments=comments)
