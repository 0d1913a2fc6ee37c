#!/usr/bin/env python3
"""Validates JSON values against the schemas of an OpenAPI 3.1 document (JSON Schema 2020-12).

The contract tests (server_test.cpp) start it once and send it requests, one JSON line each:
    {"schema": "/components/schemas/Problem", "instance": {...}}
where "schema" is a JSON Pointer into the document. It answers each with one JSON line, the
list of errors, each {"path": JSON Pointer into the instance, "message": ...}, [] when valid.
From the command line, `validate_json.py DOCUMENT POINTER INSTANCE_FILE` prints the errors
and exits 1 when there are any.

Every "$ref" resolves against the whole document (they are "#/components/..."), through
jsonschema's own resolution: the registry of `referencing` (jsonschema 4.18 and later) or
RefResolver (Debian 12's python3-jsonschema 4.10).
"""

import json
import sys

try:
    import jsonschema
    from jsonschema import Draft202012Validator
except ImportError as error:  # the message the test shows
    sys.exit("validate_json.py: %s (install python3-jsonschema: scripts/install-deps.sh)" % error)

BASE = "urn:funnelras:openapi"


def make_validator_factory(document):
    """A function from a JSON Pointer into `document` to a validator of the schema there."""
    try:
        from referencing import Registry, Resource
        from referencing.jsonschema import DRAFT202012
    except ImportError:
        resolver = jsonschema.RefResolver(base_uri=BASE, referrer=document,
                                          store={BASE: document})

        def legacy(pointer):
            return Draft202012Validator({"$ref": BASE + "#" + pointer}, resolver=resolver)

        return legacy
    registry = Registry().with_resource(
        BASE, Resource.from_contents(document, default_specification=DRAFT202012))

    def modern(pointer):
        return Draft202012Validator({"$ref": BASE + "#" + pointer}, registry=registry)

    return modern


def pointer_of(path):
    return "".join("/" + str(part).replace("~", "~0").replace("/", "~1") for part in path)


def errors_of(validator, instance):
    found = []
    for error in sorted(validator.iter_errors(instance), key=lambda e: list(map(str, e.path))):
        found.append({"path": pointer_of(error.absolute_path), "message": error.message})
    return found


def serve(document):
    factory = make_validator_factory(document)
    validators = {}
    for line in sys.stdin:
        if not line.strip():
            continue
        request = json.loads(line)
        pointer = request["schema"]
        try:
            if pointer not in validators:
                validators[pointer] = factory(pointer)
            answer = errors_of(validators[pointer], request["instance"])
        except Exception as error:  # an unresolvable pointer or $ref is an error, not a pass
            answer = [{"path": "", "message": "cannot validate: %r" % error}]
        sys.stdout.write(json.dumps(answer) + "\n")
        sys.stdout.flush()


def main(argv):
    if len(argv) not in (2, 4):
        sys.exit("usage: validate_json.py DOCUMENT [POINTER INSTANCE_FILE]")
    with open(argv[1], encoding="utf-8") as f:
        document = json.load(f)
    if len(argv) == 2:
        serve(document)
        return 0
    with open(argv[3], encoding="utf-8") as f:
        instance = json.load(f)
    errors = errors_of(make_validator_factory(document)(argv[2]), instance)
    for error in errors:
        print("%s: %s" % (error["path"] or "/", error["message"]))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
