#!/usr/bin/env python3
"""Layering check: every #include in a layer and every link of a target must be allowed.

Usage: check_layering.py ROOT [--links LINK_GRAPH]   (exit 0 = clean, 1 = violations listed)

Each top-level directory below is a layer. For each, ALLOWED_BLENDSIM lists the blendsim
libraries its files may include (as "blendsim/<lib>/..."), and FORBIDDEN lists third-party
include prefixes it must not touch. The DEM engine, for example, knows nothing of gRPC,
Protobuf, SQLite or HDF5, and no domain library includes another domain library.

With --links, LINK_GRAPH is the build's link_graph.txt (cmake/BlendsimLinkGraph.cmake: every
target's LINK_LIBRARIES and INTERFACE_LINK_LIBRARIES). LINKS below is ARCHITECTURE.md's table
for targets: what each may link directly, and what it must not reach, directly or through a
library's PUBLIC links (which hand it that library's headers too). A PRIVATE link of a static
library ($<LINK_ONLY:...>) ends up on an executable's link line without its headers, and is
not a use. Every library and executable but tests (tests/, bench/, *_test*) must have a row.
"""
import pathlib
import re
import sys

SERVICE = ["grpc", "grpcpp", "google/protobuf", "blendsim/v1/"]
SQLITE = ["sqlite3.h"]
HDF5 = ["hdf5.h", "H5"]
PLOT = ["plplot"]

# layer directory -> (blendsim libraries it may include, forbidden third-party prefixes)
LAYERS = {
    "libs/common": ([], SERVICE + SQLITE + HDF5 + PLOT + ["Eigen"]),
    "libs/dem": (["common"], SERVICE + SQLITE + HDF5 + PLOT),
    "libs/qbd": (["common"], SERVICE + SQLITE + HDF5),
    "libs/results": (["common"], SERVICE + SQLITE + PLOT),
    "libs/jobstore": (["common"], SERVICE + HDF5 + PLOT),
    "libs/blend": (["common", "dem"], SERVICE + SQLITE + HDF5 + PLOT),
    # Bulk-test measurements and the calibration optimiser: plain arrays in, numbers out.
    "libs/bulk": (["common"], SERVICE + SQLITE + HDF5 + PLOT),
    "libs/calib": (["common", "qbd"], SERVICE + SQLITE + HDF5 + PLOT),
    # Figures: PLplot charts rendered to PNG bytes; the only domain layer that draws.
    "libs/figures": (["common"], SERVICE + SQLITE + HDF5),
    # Reports: self-contained HTML from sections, tables and PNG bytes; draws nothing itself.
    "libs/report": (["common"], SERVICE + SQLITE + HDF5 + PLOT),
    # The translation layer: the one place that knows both the proto and domain types.
    "libs/spec": (["common", "dem", "blend", "qbd"], ["grpc", "grpcpp"] + SQLITE + HDF5 + PLOT),
    "libs/runner": (
        ["common", "dem", "blend", "bulk", "spec", "results", "figures"],
        ["grpc", "grpcpp"] + SQLITE,
    ),
    "server": (
        ["common", "jobstore", "spec", "calib", "qbd", "figures", "report", "rpc"],
        HDF5 + PLOT + ["blendsim/dem/"],
    ),
    "worker": (["common", "spec", "runner", "rpc"], SQLITE + PLOT),
}

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
SOURCES = {".h", ".hh", ".hpp", ".cc", ".cpp", ".cu", ".cuh"}


def check(root: pathlib.Path) -> list[str]:
    problems = []
    for layer, (allowed, forbidden) in LAYERS.items():
        base = root / layer
        if not base.is_dir():
            continue
        own = layer.split("/")[-1]
        for path in sorted(base.rglob("*")):
            if path.suffix not in SOURCES:
                continue
            for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                inc = m.group(1)
                where = f"{path.relative_to(root)}:{lineno}"
                if any(inc.startswith(f) for f in forbidden):
                    problems.append(f"{where}: layer {layer} must not include <{inc}>")
                elif inc.startswith("blendsim/") and not inc.startswith("blendsim/v1/"):
                    lib = inc.split("/")[1]
                    if lib != own and lib not in allowed:
                        problems.append(
                            f"{where}: layer {layer} may use only {sorted(allowed + [own])},"
                            f" not <{inc}>")
    return problems


GRPC_L = ["gRPC::"]
PROTOBUF_L = ["protobuf::", "blendsim_proto", "blendsim_service_proto"]
SQLITE_L = ["SQLite::"]
HDF5_L = ["HDF5::", "hdf5"]
PLOT_L = ["PkgConfig::PLPLOT", "plplot"]
PROTO_LIBS = ["blendsim_proto", "blendsim_service_proto"]
DOMAIN = ["blendsim_dem", "blendsim_blend", "blendsim_qbd", "blendsim_results",
          "blendsim_jobstore", "blendsim_bulk", "blendsim_calib", "blendsim_figures",
          "blendsim_report", "blendsim_spec", "blendsim_runner"]
SERVER = (["blendsim_common", "blendsim_jobstore", "blendsim_spec", "blendsim_calib", "blendsim_qbd",
           "blendsim_figures", "blendsim_report", "blendsim_rpc", "blendsim_server_lib"] + PROTO_LIBS,
          ["blendsim_dem"] + HDF5_L + PLOT_L)
WORKER = (["blendsim_common", "blendsim_runner", "blendsim_spec", "blendsim_rpc",
           "blendsim_worker_lib"] + PROTO_LIBS, SQLITE_L + PLOT_L)

# target -> (project targets it may link directly, link names (prefixes) it must not reach)
LINKS = {
    "blendsim_common": ([], GRPC_L + PROTOBUF_L + SQLITE_L + HDF5_L + PLOT_L),
    "blendsim_dem": (["blendsim_common"], GRPC_L + PROTOBUF_L + SQLITE_L + HDF5_L + PLOT_L),
    "blendsim_dem_kernel_": (["blendsim_common"], GRPC_L + PROTOBUF_L + SQLITE_L + HDF5_L + PLOT_L),
    "blendsim_qbd": (["blendsim_common"], GRPC_L + PROTOBUF_L + SQLITE_L + HDF5_L + PLOT_L),
    "blendsim_qbd_plot": (["blendsim_common", "blendsim_qbd"], GRPC_L + SQLITE_L),
    "blendsim_qbd_cli": (["blendsim_common", "blendsim_qbd", "blendsim_qbd_plot"], GRPC_L + SQLITE_L),
    "blendsim-qbd": (["blendsim_qbd_cli"], GRPC_L + SQLITE_L),
    "blendsim_results": (["blendsim_common"], ["blendsim_dem"] + GRPC_L + PROTOBUF_L + SQLITE_L),
    "blendsim_jobstore": (["blendsim_common"], GRPC_L + PROTOBUF_L + HDF5_L),
    "blendsim_blend": (["blendsim_common", "blendsim_dem"], GRPC_L + PROTOBUF_L + SQLITE_L + HDF5_L),
    "blendsim_bulk": (["blendsim_common"], ["blendsim_dem"] + GRPC_L + PROTOBUF_L + SQLITE_L + HDF5_L),
    "blendsim_calib": (["blendsim_common", "blendsim_qbd"],
                       ["blendsim_dem"] + GRPC_L + PROTOBUF_L + SQLITE_L + HDF5_L),
    "blendsim_figures": (["blendsim_common"], ["blendsim_dem"] + GRPC_L + PROTOBUF_L + SQLITE_L + HDF5_L),
    "blendsim_report": (["blendsim_common"],
                        ["blendsim_dem"] + PLOT_L + GRPC_L + PROTOBUF_L + SQLITE_L + HDF5_L),
    "blendsim_proto": ([], GRPC_L),
    # spec.proto's JSON Schema: the generator (a build tool) and the generated text.
    "blendsim_json_schema_gen": (["blendsim_common"], GRPC_L),
    "blendsim_spec_schema": ([], GRPC_L),
    "blendsim_spec": (["blendsim_proto", "blendsim_common", "blendsim_dem", "blendsim_blend",
                       "blendsim_qbd"], GRPC_L + SQLITE_L + HDF5_L),
    # spec's engine-facing headers (translate.h, blend_plan.h): an INTERFACE target.
    "blendsim_spec_engine": (["blendsim_spec", "blendsim_dem", "blendsim_blend"],
                             GRPC_L + SQLITE_L + HDF5_L),
    "blendsim_runner": (["blendsim_proto", "blendsim_common", "blendsim_spec",
                         "blendsim_spec_engine", "blendsim_dem",
                         "blendsim_blend", "blendsim_bulk", "blendsim_results", "blendsim_figures"],
                        GRPC_L + SQLITE_L),
    "blendsim_service_proto": (["blendsim_proto"], []),
    "blendsim_rpc": (["blendsim_common", "blendsim_service_proto"], DOMAIN),
    "blendsim_server_lib": SERVER,
    "blendsim-server": SERVER,
    "blendsim_worker_lib": WORKER,
    "blendsim-worker": WORKER,
    "blendsim_client_text": ([], SQLITE_L),
    "blendsim": (["blendsim_common", "blendsim_rpc", "blendsim_spec", "blendsim_runner",
                  "blendsim_qbd_cli", "blendsim_results", "blendsim_client_text",
                  "blendsim_spec_schema"] + PROTO_LIBS,
                 SQLITE_L),
}
# Compile settings every target links; not a dependency.
SETTINGS = {"blendsim_warnings", "blendsim_flags"}
# Reached through a PUBLIC link that CMake alone cannot remove: (target, name, first hop) ->
# why. None today.
KNOWN: dict = {}
LINK_ONLY = re.compile(r"^\$<LINK_ONLY:(.+)>$")


def read_graph(path: pathlib.Path) -> dict:
    graph = {}
    for line in path.read_text().splitlines():
        if not line.strip():
            continue
        name, kind, where, link, iface = (line.split("\t") + ["", "", "", ""])[:5]
        graph[name] = (kind, where, [x for x in link.split(";") if x],
                       [x for x in iface.split(";") if x])
    return graph


def rule_for(name: str):
    if name in LINKS:
        return LINKS[name]
    for prefix, rule in LINKS.items():
        if prefix.endswith("_") and name.startswith(prefix):
            return rule
    return None


def matches(name: str, patterns: list[str]) -> bool:
    return any(name.lower().startswith(p.lower()) for p in patterns)


def check_links(graph: dict) -> tuple[list[str], list[str]]:
    problems, known = [], []
    for name, (kind, where, link, _) in sorted(graph.items()):
        top = where.split("/")[0]
        if top in ("tests", "bench") or "_test" in name or name in SETTINGS:
            continue
        rule = rule_for(name)
        if rule is None:
            problems.append(f"link: {name} ({where}) has no row in check_layering.py LINKS "
                            "(ARCHITECTURE.md's table says what it may link)")
            continue
        may, must_not = rule
        direct = [LINK_ONLY.sub(r"\1", x) for x in link]
        for dep in direct:
            if dep in graph and dep not in SETTINGS and dep not in may and dep != name:
                problems.append(f"link: {name} links {dep}; it may link only {sorted(may)}")
            elif matches(dep, must_not):
                problems.append(f"link: {name} must not link {dep}")
        # What the direct links hand on through PUBLIC/INTERFACE links, with the first hop.
        seen = set(direct)
        frontier = [(d, d) for d in direct if d in graph]
        while frontier:
            lib, via = frontier.pop()
            for dep in graph[lib][3]:
                if LINK_ONLY.match(dep) or dep in seen:
                    continue
                seen.add(dep)
                if matches(dep, must_not):
                    why = KNOWN.get((name, dep, via))
                    line = f"link: {name} reaches {dep} through {via}'s PUBLIC links"
                    (known if why else problems).append(line + (f" (known: {why})" if why else ""))
                if dep in graph:
                    frontier.append((dep, via))
    return problems, known


def main() -> int:
    args = sys.argv[1:]
    links = None
    if "--links" in args:
        i = args.index("--links")
        links = pathlib.Path(args[i + 1])
        del args[i:i + 2]
    root = pathlib.Path(args[0] if args else ".").resolve()
    problems = check(root)
    known = []
    if links is not None:
        link_problems, known = check_links(read_graph(links))
        problems += link_problems
    for p in problems:
        print(p)
    for k in known:
        print(k)
    print(f"layering: {len(problems)} violation(s) under {root}"
          + (f", {len(known)} known link exception(s)" if known else ""))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
