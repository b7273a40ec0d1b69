#!/usr/bin/env python3
# Writes the bad API bodies of this directory (see README.txt); run from here. Each file is one
# mistake a client can make, named ROUTE--what.json.
import json

R = "RiggedFigure"  # the entry the test repository holds
bodies = {
    # evolve: POST /api/evolve
    "evolve--not_json": '{"from": ["%s",' % R,
    "evolve--array_body": json.dumps([R]),
    "evolve--from_not_array": json.dumps({"from": R}),
    "evolve--from_numbers": json.dumps({"from": [1, 2]}),
    "evolve--unknown_entry": json.dumps({"from": ["NoSuchEntry"]}),
    "evolve--traversal_name": json.dumps({"from": ["../../../../etc/passwd"]}),
    "evolve--count_string": json.dumps({"from": [R], "count": "12"}),
    "evolve--count_huge": '{"from": ["%s"], "count": 100000000000000000000000}' % R,
    "evolve--seed_negative": json.dumps({"from": [R], "seed": -1}),
    "evolve--unknown_field": json.dumps({"from": [R], "generation": 2}),
    "evolve--select_before_any_run": json.dumps({"select": [0]}),
    "evolve--run_traversal": json.dumps({"select": [0], "run": "../../../etc"}),
    # 70 000 bytes: over the 64 KiB limit of every JSON route
    "evolve--huge": json.dumps({"from": [R] * 4999 + ["x" * (70000 - 4999 * 16 - 20)]}),
    "evolve--deep": '{"from": ' + "[" * 199 + "]" * 199 + "}",
    # selection: PUT /api/evolution/selection
    "selection--not_array": json.dumps({"selected": 3}),
    "selection--before_any_run": json.dumps({"selected": [0]}),
    "selection--ids_strings": json.dumps({"selected": ["0", "1"]}),
    # animate: POST /api/animate
    "animate--unknown_entry": json.dumps({"name": "NoSuchEntry", "mode": "walk"}),
    "animate--traversal_name": json.dumps({"name": "../../../../etc/passwd", "mode": "walk"}),
    "animate--bvh_traversal": json.dumps({"name": R, "mode": "bvh", "bvh": "../../../../etc/passwd"}),
    "animate--mode_number": json.dumps({"name": R, "mode": 3}),
    "animate--name_and_evo": json.dumps({"name": R, "evo": 1, "mode": "walk"}),
    "animate--evo_before_any_run": json.dumps({"evo": 0, "mode": "walk"}),
    "animate--unknown_field": json.dumps({"name": R, "mode": "walk", "speed": 9}),
    # fabricate: POST /api/fabricate
    "fabricate--name_traversal": json.dumps({"name": "../../../etc/passwd"}),
    "fabricate--unknown_entry": json.dumps({"name": "NoSuchEntry"}),
    "fabricate--name_number": json.dumps({"name": 7}),
    "fabricate--pins_not_object": json.dumps({"name": R, "pins": [1, 2, 3]}),
    "fabricate--unknown_joint": json.dumps({"name": R, "joints": {"no_such_joint": "ball"}}),
    "fabricate--height_string": json.dumps({"name": R, "height_mm": "tall"}),
    "fabricate--deep_pins": '{"name": "%s", "pins": {"j": ' % R + "[" * 40 + "]" * 40 + "}}",
    # session: PUT /api/session
    "session--names_numbers": json.dumps({"selected": [1, 2]}),
    "session--traversal": json.dumps({"selected": ["../index.sqlite"]}),
    "session--unknown_entry": json.dumps({"selected": ["NoSuchEntry"]}),
    # jobs: POST /api/jobs
    "jobs--unknown_kind": json.dumps({"kind": "rm -rf"}),
    "jobs--upload_traversal": json.dumps({"kind": "ingest", "upload": "../../../etc"}),
    "jobs--unknown_upload": json.dumps({"kind": "ingest", "upload": "0123456789abcdef"}),
    "jobs--not_object": json.dumps("ingest"),
    "jobs--nul_in_name": '{"kind": "ingest", "upload": "0123456789abcdef", "name": "a\\u0000b"}',
}
for name, text in bodies.items():
    with open(name + ".json", "w") as f:
        f.write(text)
print(len(bodies), "files")
