#!/usr/bin/env python3
"""Reads WebDataset tar shards with Python's tarfile (as webdataset does) and prints, as JSON, every member
(name, size, mode, mtime, uid, whether its header carries the POSIX ustar magic) plus the samples grouped webdataset-style: key = path up to the first dot of the
basename, members of one sample must be consecutive. Exit 1 when a key's members are not consecutive."""
import json
import os
import sys
import tarfile

out = {"tars": []}
ok = True
for path in sys.argv[1:]:
    members, samples, seen = [], [], set()
    raw = open(path, "rb").read()
    with tarfile.open(path, "r:") as tf:
        for m in tf:
            header = raw[m.offset:m.offset + 512]
            base = os.path.basename(m.name)
            d = os.path.dirname(m.name)
            key = os.path.join(d, base.split(".", 1)[0]) if d else base.split(".", 1)[0]
            ext = base.split(".", 1)[1] if "." in base else ""
            data = tf.extractfile(m).read()
            members.append({"name": m.name, "size": m.size, "mode": m.mode, "mtime": m.mtime, "uid": m.uid,
                            "type": m.type.decode(),
                            "ustar": header[257:265] == b"ustar\x0000"})
            if samples and samples[-1]["__key__"] == key:
                samples[-1]["exts"].append(ext)
            else:
                if key in seen:
                    ok = False
                seen.add(key)
                samples.append({"__key__": key, "exts": [ext]})
            if ext == "json":
                samples[-1]["json"] = json.loads(data.decode("utf-8"))
    out["tars"].append({"tar": os.path.basename(path), "members": members, "samples": samples})
print(json.dumps(out, sort_keys=True))
sys.exit(0 if ok else 1)
