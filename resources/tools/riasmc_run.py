"""Load a RIASMC Tuner run (NAME.csv, NAME.meta.json, NAME.events.csv) into Python.

    import riasmc_run
    run = riasmc_run.load_run("runs/demo.csv")
    run.data          # pandas DataFrame, one row per sample, the CSV's columns
    run.units["y"]    # "m" (empty string: dimensionless or not known)
    run.meta["preset"], run.meta["parameters"]["controller.epsilon"]
    run.events        # pandas DataFrame: t, k, kind, key, old, new, message

Both layouts are read: the header on line 1 with the sidecar NAME.meta.json (the default),
and the older one with '#' metadata lines before the header (riasmc-tuner run
--csv-comments). A run that did not finish (NAME.csv.part) is read as well. Needs pandas
(Debian: python3-pandas). See docs/csv-format.md for the columns.
"""

import json
import os

import pandas as pd

__all__ = ["Run", "load_run", "sidecar_path"]


class Run:
    """One recorded run: data, units, meta, events and the path it came from."""

    def __init__(self, path, data, units, meta, events):
        self.path = path
        self.data = data
        self.units = units
        self.meta = meta
        self.events = events

    def __repr__(self):
        return "<Run %s: %d samples, preset %r>" % (
            self.path, len(self.data), self.meta.get("preset"))


def sidecar_path(csv_path, suffix):
    """The sidecar of a run CSV: NAME.csv (or NAME.csv.part) -> NAME + suffix."""
    base = csv_path
    if base.endswith(".part"):
        base = base[: -len(".part")]
    if base.endswith(".csv"):
        base = base[: -len(".csv")]
    return base + suffix


def _comment_metadata(lines):
    """The '#' lines of the --csv-comments layout as a metadata dict."""
    meta = {"parameters": {}, "units": {}}
    for line in lines:
        text = line[1:].strip()
        if text.startswith("param ") and " = " in text:
            key, value = text[len("param "):].split(" = ", 1)
            try:
                meta["parameters"][key] = json.loads(value)
            except ValueError:
                meta["parameters"][key] = value
        elif text.startswith("preset "):
            meta["preset"] = text[len("preset "):]
        elif text.startswith("date "):
            meta["start_time"] = text[len("date "):]
        elif text.startswith("units "):
            for item in text[len("units "):].split(", "):
                if " [" in item and item.endswith("]"):
                    name, unit = item[:-1].split(" [", 1)
                    meta["units"][name] = unit
        elif text.startswith("riasmc-tuner "):
            meta["program"], meta["version"] = text.split(" ", 1)
    return meta


def load_run(path):
    """Reads the run CSV at path, its metadata and its events."""
    comments = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            comments.append(line)
    # float_precision="round_trip": every number exactly as written (pandas' default
    # parser is off in the last digits of about a fifth of the values).
    data = pd.read_csv(path, skiprows=len(comments), dtype={"flags": str},
                       keep_default_na=False, na_values=["nan", "-nan", "NaN"],
                       float_precision="round_trip")
    if "flags" in data:
        data["flags"] = data["flags"].fillna("")
    meta = {}
    for candidate in (sidecar_path(path, ".meta.json"),
                      sidecar_path(path, ".meta.json.part")):
        if os.path.exists(candidate):
            with open(candidate, encoding="utf-8") as f:
                meta = json.load(f)
            break
    if not meta and comments:
        meta = _comment_metadata(comments)
    known = meta.get("units", {})
    units = {name: known.get(name, "") for name in data.columns}
    events_path = sidecar_path(path, ".events.csv")
    if not os.path.exists(events_path) and os.path.exists(events_path + ".part"):
        events_path += ".part"
    if os.path.exists(events_path):
        events = pd.read_csv(events_path, dtype={"key": str, "old": str, "new": str,
                                                 "message": str}, keep_default_na=False,
                             float_precision="round_trip")
    else:
        events = pd.DataFrame(columns=["t", "k", "kind", "key", "old", "new", "message"])
    return Run(path, data, units, meta, events)


if __name__ == "__main__":
    import sys

    for name in sys.argv[1:]:
        run = load_run(name)
        print(run)
        print(run.data.describe().T[["mean", "min", "max"]])
