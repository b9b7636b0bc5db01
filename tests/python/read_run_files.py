"""Opens gepbot run files with the official Python MCAP reader, as the README shows it.

Usage: read_run_files.py FINISHED... --partial PARTIAL...
A finished (or repaired) file must open with make_reader, with a summary whose message count
equals the messages read; a partial file (no footer) must read front to back with
NonSeekingReader as docs/RELIABILITY.md shows, yielding the same messages as its repair.
"""
import json
import sys

from mcap.exceptions import EndOfFile
from mcap.reader import NonSeekingReader, make_reader


def finished(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, f"{path}: no summary"
        topics = [(c.topic, json.loads(m.data)) for _, c, m in reader.iter_messages(log_time_order=False)]
        assert summary.statistics.message_count == len(topics), path
        assert topics[0][0] == "/gepbot/config", path
        return topics


def partial(path):
    out = []
    with open(path, "rb") as f:
        reader = NonSeekingReader(f, record_size_limit=None)
        try:
            for _, c, m in reader.iter_messages(log_time_order=False):
                out.append((c.topic, json.loads(m.data)))
        except EndOfFile:
            pass
    return out


def main(argv):
    split = argv.index("--partial") if "--partial" in argv else len(argv)
    done, cut = argv[:split], argv[split + 1 :]
    for path in done:
        n = len(finished(path))
        print(f"{path}: make_reader read {n} messages")
    for path in cut:
        repaired = path.replace(".partial.mcap", ".repaired.mcap")
        got, want = partial(path), finished(repaired)
        assert got == want, f"{path}: {len(got)} messages, its repair has {len(want)}"
        print(f"{path}: NonSeekingReader read {len(got)} messages, as its repair")


if __name__ == "__main__":
    main(sys.argv[1:])
