"""Issue 10's examples, one regression test each: a wrong input never destroys a file,
never turns into a quiet wrong answer, never ends in a traceback or a hang, and its
message blames what is wrong.

Each test failed before its fix (or, for the refusals, accepted the input)."""

from __future__ import annotations

import math
import os
import re
import time

import pytest

from tmacdr.cli import main
from tmacdr.cli._paths import package_root
from tmacdr.errors import UserError
from tmacdr.scenario import load_scenario, parse_scenario
from test_resolution import merge_yaml

MADRID_1 = (package_root() / "scenarios" / "madrid-1.yaml").read_text(encoding="utf-8")


def one_error_line(err: str) -> str:
    """The only line on stderr: no traceback, no second line, no control character."""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert not re.search(r"[\x00-\x08\x0b-\x1f\x7f]", lines[0]), repr(lines[0])
    return lines[0]


def refused(text: str, *words: str) -> str:
    """Loading ``text`` fails with one line that holds every one of ``words``."""
    with pytest.raises(UserError) as ex:
        parse_scenario(text, "s.yaml")
    msg = str(ex.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg
    return msg


def madrid(old: str, new: str, count: int = 1) -> str:
    assert old in MADRID_1, old
    return MADRID_1.replace(old, new, count)


def snapshot(root) -> dict:
    """Every file under root: (size, mtime, content) by relative path."""
    out = {}
    for dirpath, _, files in os.walk(root):
        for f in files:
            p = os.path.join(dirpath, f)
            st = os.stat(p)
            out[os.path.relpath(p, root)] = (st.st_size, st.st_mtime_ns, open(p, "rb").read())
    return out


# --- outputs: nothing of the user's overwritten or deleted ---------------------------------

@pytest.mark.parametrize("bad", ["../victim", "/tmp/victim", "./A3", "A 3", "A3.csv",
                                 "CON", "x" * 33, "-A3", "\u00c93"])
def test_ids_outside_the_character_set_are_refused(bad):
    text = merge_yaml().replace("{id: L,", "{id: " + repr(bad).replace("'", '"') + ",")
    msg = refused(text, "traffic[0].id", "letters")
    assert "\x1b" not in msg


def test_an_id_like_dotdot_victim_writes_nothing_outside_out(tmp_path, capsys):
    victim = tmp_path / "victim.csv"
    victim.write_text("keep me")
    s = tmp_path / "s.yaml"
    s.write_text(merge_yaml().replace("{id: L,", "{id: ../victim,"))
    rc = main(["predict", str(s), "--out", str(tmp_path / "out")])
    assert rc == 2
    assert "traffic[0].id" in one_error_line(capsys.readouterr().err)
    assert victim.read_text() == "keep me"


def test_ids_that_differ_in_case_only_collide():
    text = merge_yaml().replace("{id: L,", "{id: a3,").replace("{id: R,", "{id: A3,")
    refused(text, "traffic[1].id", "already used", "differ in case")


def test_id_010_stays_the_string_010():
    sc = parse_scenario(merge_yaml().replace("{id: L,", "{id: 010,"), "s.yaml")
    assert sc.ids[0] == "010"


def test_detect_refuses_to_overwrite_its_own_scenario(tmp_path, capsys):
    s = tmp_path / "s.yaml"
    s.write_text(MADRID_1)
    rc = main(["detect", str(s), "--json", str(s)])
    assert rc == 2
    line = one_error_line(capsys.readouterr().err)
    assert "--json" in line and "the scenario file" in line
    assert s.read_text() == MADRID_1


def test_solve_and_export_refuse_to_overwrite_their_inputs(tmp_path, capsys):
    s = tmp_path / "s.yaml"
    s.write_text(merge_yaml())
    link = tmp_path / "link.json"
    link.symlink_to(s)                     # the same file under another name
    for argv in (["solve", str(s), "--json", str(link), "--quiet"],
                 ["export", str(s), "--format", "csv", "--out", str(s)]):
        assert main(argv) == 2
        assert "an input of this command" in one_error_line(capsys.readouterr().err)
    assert s.read_text() == merge_yaml()


def test_sweep_refuses_to_write_its_table_over_its_scenario(tmp_path, capsys):
    s = tmp_path / "s.yaml"
    s.write_text(merge_yaml())
    link = tmp_path / "table.csv"
    link.symlink_to(s)                     # a table name that is the scenario itself
    rc = main(["sweep", str(s), "--engine", "serial", "--max-iterations", "5",
               "--out", str(link), "--quiet"])
    assert rc == 2
    line = one_error_line(capsys.readouterr().err)
    assert "--out" in line and "the scenario file" in line
    assert s.read_text() == merge_yaml()


def test_export_refuses_to_overwrite_a_resolved_trajectory(tmp_path, capsys):
    d = tmp_path / "run" / "resolved"
    d.mkdir(parents=True)
    (d / "L.csv").write_text("x")
    rc = main(["export", "madrid-1", "--format", "csv", "--resolved", str(tmp_path / "run"),
               "--out", str(d / "L.csv")])
    assert rc == 2
    assert "resolved trajectory" in one_error_line(capsys.readouterr().err)
    assert (d / "L.csv").read_text() == "x"


def test_predict_refuses_an_out_dir_where_its_scenario_would_be_overwritten(tmp_path, capsys):
    s = tmp_path / "L.csv"                 # a scenario whose name is an output's
    s.write_text(merge_yaml())
    assert main(["predict", str(s), "--out", str(tmp_path)]) == 2
    assert "the scenario file" in one_error_line(capsys.readouterr().err)
    assert s.read_text() == merge_yaml()


@pytest.mark.parametrize("option", ["--json", "--out"])
def test_outputs_inside_the_installed_package_are_refused(tmp_path, capsys, option):
    target = package_root() / "scenarios" / ("x.json" if option == "--json" else "out")
    argv = (["detect", "madrid-1", "--json", str(target)] if option == "--json"
            else ["predict", "madrid-1", "--out", str(target)])
    assert main(argv) == 2
    assert "inside the installed tmacdr package" in one_error_line(capsys.readouterr().err)
    assert not target.exists()


def test_files_tmacdr_does_not_write_are_left_alone_and_the_cli_says_where(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "sub").mkdir(parents=True)
    (out / "notes.txt").write_text("mine")
    (out / "other.csv").write_text("a,b\n1,2\n")
    (out / "sub" / "L.csv").write_text("not ours")
    before = snapshot(out)
    s = tmp_path / "s.yaml"
    s.write_text(merge_yaml())
    assert main(["predict", str(s), "--out", str(out)]) == 0
    assert main(["detect", str(s), "--json", str(out / "d.json")]) == 0
    text = capsys.readouterr().out
    assert f"wrote 2 files to {out} (--out)" in text
    assert f"wrote {out / 'd.json'} (--json)" in text
    after = snapshot(out)
    assert {k: v for k, v in after.items() if k in before} == before
    assert set(after) - set(before) == {"L.csv", "R.csv", "d.json"}


# --- silently wrong results ------------------------------------------------------------------

def test_an_exact_reversal_is_refused_naming_the_fix():
    text = madrid("waypoints: [BAN, {fix: OBK, modifiable: true}, TAGOM, DW, FINAL]",
                  "waypoints: [BAN, {fix: OBK, modifiable: true}, TAGOM, OBK, TAGOM, DW, FINAL]")
    refused(text, "airspace.routes.BARAHONA.waypoints[2]", "reverses at TAGOM",
            "OBK -> TAGOM -> OBK")


def test_a_turn_over_the_limit_is_refused_naming_the_fix():
    # X lies 10 NM from TAGOM, 15 deg off the way back to OBK: the route turns 165 deg
    # (OBK of the routes re-tuned for issue 12: north of TAGOM, inbound course 173 deg)
    text = madrid("    DW: {lat_deg", "    X: {lat_deg: 41.14895, lon_deg: -3.40174}\n    DW: {lat_deg")
    text = text.replace("waypoints: [BAN, {fix: OBK, modifiable: true}, TAGOM, DW, FINAL]",
                        "waypoints: [BAN, {fix: OBK, modifiable: true}, TAGOM, X, DW, FINAL]")
    msg = refused(text, "airspace.routes.BARAHONA.waypoints[2]", "the route turns",
                  "at TAGOM (OBK -> TAGOM -> X)")
    assert float(re.search(r"turns ([0-9.]+) deg", msg).group(1)) == pytest.approx(165, abs=1)


def test_a_leg_shorter_than_its_turns_is_refused_naming_the_fix_and_the_bank():
    sc = parse_scenario(madrid("bank_deg: 25", "bank_deg: 10"), "s.yaml")
    with pytest.raises(UserError) as ex:
        sc.nominal_trajectories()
    msg = str(ex.value)
    assert "the fly-by turn at DW" in msg and "settings.bank_deg (now 10 deg)" in msg
    assert not re.search(r"-\d+ m", msg)        # no negative distance


def _tma_vertices(text: str) -> list[str]:
    """The lines of the scenario's airspace.tma vertices."""
    return [ln for ln in text.split("\n") if ln.startswith("    - {lat_deg: ")]


def test_a_tma_that_leaves_out_the_runway_is_refused():
    # the circle's vertices south of 40.7 N (the threshold is at 40.52 N) cut off by one
    # east-west edge at 40.7 N
    south = [ln for ln in _tma_vertices(MADRID_1)
             if float(ln.split("lat_deg: ")[1].split(",")[0]) < 40.7]
    text = MADRID_1.replace(south[0], "    - {lat_deg: 40.7, lon_deg: -2.05}", 1)
    text = text.replace(south[-1], "    - {lat_deg: 40.7, lon_deg: -5.1}", 1)
    for ln in south[1:-1]:
        text = text.replace(ln + "\n", "", 1)
    refused(text, "airspace.tma", "runway threshold (18R) lies outside")


def test_a_tma_that_crosses_itself_is_refused():
    v = _tma_vertices(MADRID_1)
    text = madrid(f"{v[17]}\n{v[18]}", f"{v[18]}\n{v[17]}")
    # the swapped pair is tma[17], tma[18] of the 36-vertex circle: edge tma[16]-tma[17]
    # then meets edge tma[18]-tma[19]
    refused(text, "airspace.tma[16]", "crosses itself")


def _east(text: str, d_deg: float) -> str:
    """Every longitude moved east by d_deg, wrapped into [-180, 180]."""
    def move(m: re.Match) -> str:
        v = float(m.group(1)) + d_deg
        return f"lon_deg: {(v + 180.0) % 360.0 - 180.0 if v != 180.0 else 180.0:g}"
    return re.sub(r"lon_deg: (-?[0-9.]+)", move, text)


def test_a_tma_across_the_antimeridian_is_one_polygon():
    sc = parse_scenario(_east(merge_yaml(), 180.0), "anti.yaml")
    lons = [math.degrees(x) for x in sc.tma.lon]
    assert min(lons) < 0 < max(lons) or max(lons) > 180   # it does cross
    # and the same traffic in the same airspace at 0 deg E has the same margins
    from tmacdr.detection import detect

    base = parse_scenario(merge_yaml(), "m.yaml")
    ra = detect(sc.nominal_trajectories(), sc.settings.detection(), tma=sc.tma)
    rb = detect(base.nominal_trajectories(), base.settings.detection(), tma=base.tma)
    assert ra.pairs[0].margin == pytest.approx(rb.pairs[0].margin, abs=1e-6)


def test_terminal_escapes_in_ids_never_reach_the_terminal(tmp_path, capsys):
    s = tmp_path / "s.yaml"
    s.write_text(merge_yaml().replace("{id: L,", '{id: "\\e[2J\\e[31mL",'))
    assert main(["detect", str(s)]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "\x1b" not in line and "\\x1b" in line


def test_an_error_naming_a_path_with_escapes_is_printed_escaped(tmp_path, capsys):
    assert main(["detect", str(tmp_path / "no\x1b[31mpe\nx.yaml")]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "\\x1b" in line


# --- tracebacks and hangs on small files ---------------------------------------------------

BILLION_LAUGHS = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n" + "".join(
    f"{chr(98 + k)}: &{chr(98 + k)} [{', '.join(['*' + chr(97 + k)] * 9)}]\n" for k in range(8))


@pytest.mark.parametrize("text, words", [
    (BILLION_LAUGHS, ["more than 200,000 values", "aliases"]),
    ("a: &a [*a]\n", ["nested more than 40", "recursive alias"]),
    ("a: " + "[" * 5000 + "]" * 5000 + "\n", ["nested too deeply"]),
    ("a: " + "[" * 60 + "]" * 60 + "\n", ["nested more than 40"]),
    ("name: !!int abc\n", ["s.yaml:1", "'abc' is not a valid int"]),
    ("name: !!binary aGVsbG8=\n", ["s.yaml:1", "the tag !!binary is not supported"]),
    ("name: !!python/object:os.system x\n", ["the tag"]),
    ("base: &b {x: 1}\nother:\n  <<: *b\n", ["s.yaml:3", "merge keys"]),
    ("name: a\x07b\n", ["s.yaml:1", "not allowed", "#x0007"]),
    ('name: "a\\x07b"\n', ["s.yaml:1", "control characters"]),
    ("? [a, b]\n: c\n", ["a key must be a plain word"]),
])
def test_hostile_yaml_is_one_line(text, words):
    t0 = time.process_time()
    refused(text, *words)
    assert time.process_time() - t0 < 10.0     # a hang, not a speed measurement


def test_a_400_digit_integer_is_one_line():
    refused(merge_yaml().replace("mass_kg: 60000", "mass_kg: " + "9" * 400, 1),
            "traffic[0].entry.mass_kg", "digits")
    refused(merge_yaml().replace("seed: 7", "seed: " + "9" * 400), "settings.seed",
            "out of range")
    refused(merge_yaml().replace("seed: 7", "seed: " + "9" * 30), "settings.seed",
            "out of range")


def test_a_detection_step_of_a_microsecond_is_refused_at_the_setting():
    refused(merge_yaml().replace("seed: 7", "seed: 7, detection_step_s: 1e-6"),
            "settings.detection_step_s", "1e-06 s is out of range")


def test_export_step_of_a_nanosecond_is_refused_before_allocating(tmp_path, capsys):
    t0 = time.process_time()
    rc = main(["export", "madrid-1", "--format", "geojson", "--step", "1e-9",
               "--out", str(tmp_path / "x.geojson")])
    assert rc == 2
    assert "--step" in one_error_line(capsys.readouterr().err)
    assert time.process_time() - t0 < 30.0
    assert not (tmp_path / "x.geojson").exists()


@pytest.mark.parametrize("content", ["", "flight_id,t\n", "garbage \x00\x01 not a csv\n\"\n"])
def test_empty_or_broken_resolved_csvs_are_one_line(tmp_path, capsys, content):
    d = tmp_path / "run" / "resolved"
    d.mkdir(parents=True)
    for fid in ("A1", "A2", "A3", "A4"):
        (d / f"{fid}.csv").write_text(content)
    rc = main(["export", "madrid-1", "--format", "csv", "--resolved", str(tmp_path / "run"),
               "--out", str(tmp_path / "x.csv")])
    assert rc == 2
    assert "A1.csv" in one_error_line(capsys.readouterr().err)


# --- misleading messages -------------------------------------------------------------------

def test_mass_6e4_is_60000_kg():
    sc = parse_scenario(madrid("mass_kg: 59896", "mass_kg: 6e4"), "s.yaml")
    assert sc.flight("A3").entry.mass_kg == 60000.0


@pytest.mark.parametrize("value, words", [("'60000'", ["quoted string", "remove the quotes"]),
                                          ("060000", ["leading zero", "octal", "write 60000"]),
                                          ("16:40:00", ["sexagesimal"])])
def test_numbers_yaml_1_1_reads_otherwise_are_refused(value, words):
    refused(madrid("mass_kg: 59896", f"mass_kg: {value}"), "traffic[2].entry.mass_kg", *words)


def test_a_fix_on_the_other_side_of_the_world_is_too_far_not_a_speed_problem():
    msg = refused(madrid("W1: {lat_deg: 41.114089, lon_deg: -2.094844}",
                         "W1: {lat_deg: -41.114089, lon_deg: 177.4}"),
                  "airspace.fixes.W1", "from the runway threshold of LEMD")
    assert "stop condition" not in msg


def test_ranges_are_printed_unrounded():
    refused(madrid("t_s: 300", "t_s: 86400.001"), "86400.001 s is out of range",
            "[-86400, 86400]")


def test_a_tiny_bank_is_blamed_on_the_setting():
    msg = refused(madrid("bank_deg: 25", "bank_deg: 1e-6"), "settings.bank_deg", "1e-06")
    assert "traffic" not in msg


def test_the_shipped_scenarios_still_load():
    for name in ("madrid-1", "madrid-2"):
        assert len(load_scenario(name).flights) >= 4


def test_solve_says_where_it_wrote_and_leaves_other_files_alone(tmp_path, capsys):
    out = tmp_path / "R"
    (out / "nominal").mkdir(parents=True)
    (out / "nominal" / "notes.md").write_text("mine")
    (out / "keep.csv").write_text("x")
    before = snapshot(out)
    s = tmp_path / "s.yaml"
    s.write_text(merge_yaml())
    rc = main(["solve", str(s), "--out", str(out), "--json", str(tmp_path / "r.json"),
               "--quiet"])
    assert rc == 0
    text = capsys.readouterr().out
    assert f"wrote {out}/nominal/<id>.csv, {out}/resolved/<id>.csv" in text and "(--out)" in text
    assert f"wrote {tmp_path / 'r.json'} (--json)" in text
    after = snapshot(out)
    assert {k: v for k, v in after.items() if k in before} == before
    assert {"nominal/L.csv", "resolved/R.csv", "summary.json"} <= set(after)


def test_ids_of_intents_built_in_python_are_checked_before_naming_a_file():
    from tmacdr.ids import file_name

    assert file_name("A3") == "A3.csv"
    for bad in ("../victim", "/abs", "a/b", "", "."):
        with pytest.raises(UserError):
            file_name(bad)


@pytest.mark.parametrize("n, words", [(5001, "5,001 flights, more than 5,000"),
                                      (4400, "routes add up to 505,286 NM")])
def test_traffic_too_large_to_predict_in_bounded_memory_is_refused_before_predicting(n, words):
    flight = ("  - {id: F%d, type: A320, route: LEFT,\n"
              "     entry: {t_s: 0, phase: cas-descent, altitude_ft: 20000, mass_kg: 60000}}\n")
    head, _, tail = merge_yaml().partition("traffic:\n")
    tail = tail[tail.index("settings:"):]
    many = head + "traffic:\n" + "".join(flight % k for k in range(n)) + tail
    t0 = time.process_time()
    refused(many, "traffic", words)
    assert time.process_time() - t0 < 30.0


def test_export_to_standard_output_is_refused_not_written_as_a_file_named_dash(tmp_path,
                                                                            capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["export", "madrid-1", "--format", "csv", "--out", "-"]) == 2
    assert "standard output" in one_error_line(capsys.readouterr().err)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [["detect", "a" * 5000],
                                  ["detect", "madrid-1", "--json", "b" * 300 + ".json"],
                                  ["predict", "madrid-1", "--out", "c" * 300]])
def test_a_path_the_file_system_refuses_is_one_line(tmp_path, capsys, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    line = one_error_line(capsys.readouterr().err)
    assert len(line) < 300 and ("too long" in line or "File name" in line), line


def test_a_huge_scenario_file_is_refused_before_it_is_read(tmp_path, capsys):
    big = tmp_path / "big.yaml"
    with open(big, "wb") as f:          # sparse: 100 MB that take no disk
        f.truncate(100_000_000)
    t0 = time.process_time()
    assert main(["detect", str(big)]) == 2
    assert "100,000,000 bytes" in one_error_line(capsys.readouterr().err)
    assert time.process_time() - t0 < 5.0


# --- the final course given the wrong way round (issue 14) -----------------------------------

def _line_of_key(text: str, key: str) -> int:
    return next(k for k, ln in enumerate(text.splitlines(), 1) if ln.strip().startswith(key))


def test_a_reversed_final_course_is_told_as_such_naming_the_field_and_the_fix():
    """final_course_deg given as the reciprocal: the final_nm fix moves to the far side of
    the runway, so the route would turn 170 deg onto the final. The message names the
    file and line of final_course_deg, the field, and the course to give."""
    text = madrid("final_course_deg: 179.76", "final_course_deg: 359.76")
    msg = refused(text, f"s.yaml:{_line_of_key(text, 'final_course_deg')}: "
                  "airspace.runway.final_course_deg:", "far side of the runway",
                  "(DW -> FINAL -> the threshold)", "give final_course_deg: 179.76")
    assert "remove the repeated legs" not in msg


def test_a_final_leg_flown_against_the_final_course_names_the_final_course():
    """The last fix by coordinates on the centreline, the final course reversed: the
    final leg runs against it, and the message names final_course_deg and its reverse."""
    from tmacdr.constants import R_EARTH_M
    from tmacdr.geodesy import rhumb_destination
    from tmacdr.units import nm_to_m

    lat, lon = rhumb_destination(math.radians(40.522107), math.radians(-3.574772),
                                 math.radians(179.76 + 180.0), float(nm_to_m(20.0)), R_EARTH_M)
    text = madrid("FINAL: {final_nm: 20}",
                  f"FINAL: {{lat_deg: {math.degrees(lat):.6f}, lon_deg: {math.degrees(lon):.6f}}}")
    text = text.replace("final_course_deg: 179.76", "final_course_deg: 359.76")
    refused(text, "airspace.runway.final_course_deg:", "FINAL -> the threshold on course 179.8 deg",
            "180 deg against it", "give final_course_deg: 179.76")


def test_a_turn_onto_the_final_that_no_course_would_fix_stays_a_route_error():
    """A route that crosses the runway and comes back to the final fix: reversing the
    course would not help (the turn at FINAL stays over the limit either way), so a turn
    of the route is named, as before."""
    text = madrid("    DW: {lat_deg", "    X: {lat_deg: 40.40, lon_deg: -3.58}\n    DW: {lat_deg")
    text = text.replace("waypoints: [BAN, {fix: OBK, modifiable: true}, TAGOM, DW, FINAL]",
                        "waypoints: [BAN, {fix: OBK, modifiable: true}, TAGOM, DW, X, FINAL]")
    msg = refused(text, "airspace.routes.BARAHONA.waypoints[", "the route turns",
                  "remove the repeated legs")
    assert "final_course_deg" not in msg


# --- BADA directories are inputs too ---------------------------------------------------------

def _bada_scenario(tmp_path):
    """The merge scenario with L flown from a copy of the BADA demo files in tmp/bada."""
    import shutil

    from tmacdr.aircraft.bada3 import demo_directory

    bada = tmp_path / "bada"
    shutil.copytree(demo_directory(), bada)
    s = tmp_path / "s.yaml"
    s.write_text(merge_yaml().replace("{id: L, type: A320,",
                                      f"{{id: L, type: A320, performance: 'bada3:{bada}:J2M',", 1))
    return s, bada


def test_outputs_in_or_around_a_bada_directory_are_refused(tmp_path, capsys):
    """An --out that is the scenario's BADA directory, lies inside it or contains it is
    refused before any work, naming the directory; nothing is written there."""
    s, bada = _bada_scenario(tmp_path)
    before = snapshot(bada)
    cases = [(["predict", str(s), "--out", str(bada)], "is"),
             (["solve", str(s), "--out", str(bada / "run"), "--quiet"], "lies inside"),
             (["predict", str(s), "--out", str(tmp_path)], "contains"),
             (["detect", str(s), "--json", str(bada / "d.json")], "lies inside"),
             (["solve", str(s), "--report", str(tmp_path), "--quiet"], "contains")]
    for argv, rel in cases:
        assert main(argv) == 2, argv
        line = one_error_line(capsys.readouterr().err)
        assert "a BADA 3 directory of the scenario" in line and str(bada) in line, line
        if rel != "is":
            assert f" {rel} " in line, line
    assert snapshot(bada) == before
    assert not (bada / "run").exists()
    out = tmp_path / "out"
    assert main(["predict", str(s), "--out", str(out)]) == 0      # beside it is fine
    assert {p.name for p in out.iterdir()} == {"L.csv", "R.csv"}
