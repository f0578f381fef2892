"""Dumps what pyulog reads of a ULog file as JSON, for the Rust tests to check.

usage: ulog_dump.py LOG.ulg OUT.json

Writes {"info": {key: value}, "params": {name: [value, "int"|"float"]},
"topics": {name: {field: {"type": type_str, "values": [...]}}}} for multi_id 0 of every topic,
NaN and infinities written as null.
"""
import json
import math
import sys

from pyulog import ULog


def clean(v):
    v = v.item() if hasattr(v, "item") else v
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def main():
    path, out = sys.argv[1], sys.argv[2]
    ulog = ULog(path)
    topics = {}
    for d in ulog.data_list:
        if d.multi_id != 0:
            continue
        fields = {}
        for f in d.field_data:
            fields[f.field_name] = {
                "type": f.type_str,
                "values": [clean(v) for v in d.data[f.field_name]],
            }
        topics[d.name] = fields
    params = {
        k: [clean(v), "int" if isinstance(v, int) else "float"]
        for k, v in ulog.initial_parameters.items()
    }
    info = {k: str(v) for k, v in ulog.msg_info_dict.items()}
    with open(out, "w", encoding="utf-8") as f:
        json.dump({"info": info, "params": params, "topics": topics}, f)


if __name__ == "__main__":
    main()
