#!/usr/bin/env python3
"""Check Kubernetes Indexed Job manifests that run a sharded glint sweep, offline.

    k8s-validate.py [--kube 1.25,1.37] [--shards N] MANIFEST...

Three layers, each of which must pass:

1. The official schema: every document against the JSON schema of its kind, generated from
   Kubernetes' OpenAPI definitions and bundled by the PyPI package kubernetes-validate, in
   its strict form (unknown fields rejected), for each Kubernetes version of --kube (default:
   the oldest and the newest the package bundles, so that the manifest uses no field the
   older one lacks).
2. Rules of the Job API that the schema cannot express and the API server enforces (ValidateJob
   in Kubernetes' pkg/apis/batch/validation): counts and limits non-negative; Indexed mode
   needs completions and a parallelism of at most 10^5; `NAME-(completions-1)`, the last
   pod's hostname, must be a DNS-1123 label; a Job's pods restart Never or OnFailure (the
   pod default, Always, is refused). And every volume mount names a volume of the pod.
3. What a sharded glint sweep needs: completionMode Indexed; a container running
   `glint sweep ... --shard auto --out DIR` with DIR on an emptyDir or PersistentVolumeClaim
   volume and distinct per pod ($(JOB_COMPLETION_INDEX) in it); GLINT_SHARD_COUNT, if set,
   equal to completions; with --shards N, completions equal to N.

Prints one line per problem (`FILE: [DOC] PATH: what is wrong`) and `OK FILE` per valid
file; exit 0 when all are valid, 1 when one is not, 2 when the checker cannot run.

Pitfalls of the package's own command line (`kubernetes-validate --strict`), avoided here:
a document whose kind/apiVersion has no schema (a misspelt `batch/v2`) is only a warning,
with exit status 0; PyYAML keeps the last of two equal keys without a word (kubectl refuses
them), so the loader below refuses them; and the schema has no enum for completionMode or
restartPolicy, and `required` only for a handful of fields (a Job needs only `template`).
"""

import argparse
import re
import sys

try:
    import yaml
    import kubernetes_validate
    from kubernetes_validate import utils as kv_utils
except ImportError as e:  # pragma: no cover - reported to the caller
    print(f"k8s-validate: cannot import {e.name}: pip install kubernetes-validate", file=sys.stderr)
    sys.exit(2)

MAX_INDEXED_PARALLELISM = 100_000
DNS1123_LABEL = re.compile(r"[a-z0-9]([-a-z0-9]*[a-z0-9])?")


class UniqueKeyLoader(yaml.SafeLoader):
    """A YAML loader that refuses a mapping with the same key twice."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep)


def is_int(v):
    return isinstance(v, int) and not isinstance(v, bool)


def schema_problems(doc, versions):
    out = []
    for v in versions:
        try:
            kubernetes_validate.validate(doc, v, strict=True)
        except kubernetes_validate.ValidationError as e:
            path = ".".join(str(p) for p in e.path) or "(top)"
            out.append(f"{path}: {e.message} (Kubernetes {kv_utils.major_minor(v)} schema)")
        except kubernetes_validate.SchemaNotFoundError as e:
            out.append(f"apiVersion/kind: {e.message}")
        except Exception as e:  # a version the package lacks, a broken schema
            out.append(f"(top): cannot validate against Kubernetes {v}: {e}")
    return out


def job_problems(doc, shards):
    out = []
    if doc.get("apiVersion") != "batch/v1" or doc.get("kind") != "Job":
        return [f"apiVersion/kind: {doc.get('apiVersion')}/{doc.get('kind')}, not batch/v1 Job"]
    spec = doc.get("spec") or {}
    pod = (spec.get("template") or {}).get("spec") or {}

    for f in ("parallelism", "completions", "backoffLimit", "activeDeadlineSeconds",
              "ttlSecondsAfterFinished"):
        if is_int(spec.get(f)) and spec[f] < 0:
            out.append(f"spec.{f}: {spec[f]}; must be non-negative")
    mode = spec.get("completionMode")
    if mode != "Indexed":
        shown = "missing (NonIndexed)" if mode is None else repr(mode)
        out.append(f"spec.completionMode: {shown}; a sharded sweep needs Indexed")
    completions = spec.get("completions")
    if not is_int(completions) or completions < 1:
        out.append(f"spec.completions: {completions!r}; an Indexed Job of shards needs 1 or more")
        completions = None
    parallelism = spec.get("parallelism")
    if is_int(parallelism) and parallelism > MAX_INDEXED_PARALLELISM:
        out.append(f"spec.parallelism: {parallelism}; at most {MAX_INDEXED_PARALLELISM} when Indexed")
    name = (doc.get("metadata") or {}).get("name")
    if not isinstance(name, str):
        out.append("metadata.name: missing")
    elif completions is not None:
        host = f"{name}-{completions - 1}"
        if len(host) > 63 or not DNS1123_LABEL.fullmatch(host):
            out.append(
                f"metadata.name: {name!r}; the last pod's hostname {host!r} is no DNS-1123 label "
                "(lower-case letters, digits, '-', at most 63 characters)"
            )
    if pod.get("restartPolicy") not in ("Never", "OnFailure"):
        out.append(
            f"spec.template.spec.restartPolicy: {pod.get('restartPolicy')!r}; "
            "a Job needs Never or OnFailure"
        )
    if shards is not None and completions is not None and completions != shards:
        out.append(f"spec.completions: {completions}, not the {shards} shards expected")

    volumes = {v.get("name"): v for v in pod.get("volumes") or []}
    containers = pod.get("containers") or []
    for i, c in enumerate(containers):
        for j, m in enumerate(c.get("volumeMounts") or []):
            if m.get("name") not in volumes:
                out.append(
                    f"spec.template.spec.containers.{i}.volumeMounts.{j}.name: "
                    f"{m.get('name')!r} is no volume of the pod"
                )

    sweeps = [(i, c) for i, c in enumerate(containers) if is_glint_sweep(c)]
    if len(sweeps) != 1:
        out.append(
            f"spec.template.spec.containers: {len(sweeps)} containers run `glint sweep`; "
            "want exactly one"
        )
        return out
    i, c = sweeps[0]
    where = f"spec.template.spec.containers.{i}"
    argv = list(c.get("command") or []) + list(c.get("args") or [])
    shard = option(argv, "--shard")
    if shard != "auto":
        out.append(f"{where}.args: --shard {shard!r}; want --shard auto")
    out_dir = option(argv, "--out")
    if out_dir is None:
        out.append(f"{where}.args: no --out")
    else:
        if "$(JOB_COMPLETION_INDEX)" not in out_dir:
            out.append(f"{where}.args: --out {out_dir} is the same for every pod")
        mounts = [
            m
            for m in c.get("volumeMounts") or []
            if out_dir == m.get("mountPath") or out_dir.startswith(m.get("mountPath", "").rstrip("/") + "/")
        ]
        if not mounts:
            out.append(f"{where}.args: --out {out_dir} is on no mounted volume")
        else:
            vol = volumes.get(max(mounts, key=lambda m: len(m.get("mountPath", ""))).get("name"), {})
            if "emptyDir" not in vol and "persistentVolumeClaim" not in vol:
                out.append(
                    f"{where}.args: --out {out_dir} is on volume {vol.get('name')!r}, "
                    "neither emptyDir nor persistentVolumeClaim"
                )
    for e in c.get("env") or []:
        if e.get("name") == "GLINT_SHARD_COUNT" and completions is not None:
            if str(e.get("value")) != str(completions):
                out.append(
                    f"{where}.env: GLINT_SHARD_COUNT={e.get('value')!r}, "
                    f"but completions is {completions}"
                )
    return out


def is_glint_sweep(container):
    argv = list(container.get("command") or []) + list(container.get("args") or [])
    return (
        len(argv) >= 2
        and isinstance(argv[0], str)
        and argv[0].rsplit("/", 1)[-1] == "glint"
        and argv[1] == "sweep"
    )


def option(argv, name):
    """The value of `name V` or `name=V` in argv, or None."""
    for k, a in enumerate(argv):
        if a == name and k + 1 < len(argv):
            return argv[k + 1]
        if isinstance(a, str) and a.startswith(name + "="):
            return a[len(name) + 1 :]
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("manifests", nargs="+")
    ap.add_argument("--kube", help="comma-separated Kubernetes versions (default: oldest,newest bundled)")
    ap.add_argument("--shards", type=int, help="the number of shards the Job must have")
    a = ap.parse_args()
    bundled = sorted(set(kv_utils.all_versions()), key=lambda v: [int(x) for x in v.split(".")])
    versions = a.kube.split(",") if a.kube else [bundled[0], bundled[-1]]
    bad = 0
    for path in a.manifests:
        try:
            with open(path) as f:
                docs = [d for d in yaml.load_all(f, Loader=UniqueKeyLoader) if d is not None]
        except (OSError, yaml.YAMLError) as e:
            print(f"{path}: {e}".replace("\n", " "))
            bad += 1
            continue
        problems = []
        if not docs:
            problems.append("(file): no document")
        for n, doc in enumerate(docs):
            if not isinstance(doc, dict):
                problems.append(f"[{n}] (top): not a mapping")
                continue
            for p in schema_problems(doc, versions) + job_problems(doc, a.shards):
                problems.append(f"[{n}] {p}")
        for p in problems:
            print(f"{path}: {p}")
        if problems:
            bad += 1
        else:
            print(f"OK {path} (Kubernetes {', '.join(kv_utils.major_minor(v) for v in versions)})")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
