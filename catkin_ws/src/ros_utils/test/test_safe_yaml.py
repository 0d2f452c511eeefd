"""ros_utils.params' YAML loader and message helpers against hostile input (issue 12, item 4).

The hostile files are loaded in a subprocess that reports its own CPU time and peak RSS (getrusage), so a
regression shows as a bound exceeded, not as a hung or killed test run.
"""
import dataclasses
import json
import os
import subprocess
import sys
import textwrap

import pytest
import yaml

from ros_utils.params import (ConfigError, MAX_YAML_BYTES, SAFE_LOADER, check_name, check_seed, load_config,
                              load_yaml_config, load_yaml_file, short_repr)
from ros_utils.testing import stop_process_tree

# measured on the 2-core dev machine (load 2-3): each refusal takes 0.1-8 ms CPU; the whole child (Python start,
# import yaml) 0.1 s CPU, 0.13-0.36 s wall, 14-17 MB peak RSS (VmHWM). The bounds are the issue's, >= 6x those.
LOAD_CPU_LIMIT_S = 1.0
MAX_RSS_LIMIT_KB = 100 * 1024
MESSAGE_LIMIT = 1024

# the classic billion laughs: 9 levels of 10 references, 10**9 strings once expanded
BILLION_LAUGHS = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    f"{level}: &{level} [{', '.join([f'*{previous}'] * 10)}]\n"
    for previous, level in zip("abcdefgh", "bcdefghi"))


@dataclasses.dataclass
class Small:
    gain: float = 1.0


CHILD = textwrap.dedent("""
    import json, resource, sys, time
    from ros_utils.params import ConfigError, load_yaml_file
    cpu0, wall0 = time.process_time(), time.perf_counter()
    try:
        load_yaml_file(sys.argv[1])
        error = None
    except ConfigError as exc:
        error = str(exc)
    cpu_s, wall_s = time.process_time() - cpu0, time.perf_counter() - wall0
    usage = resource.getrusage(resource.RUSAGE_SELF)
    with open("/proc/self/status") as status:
        hwm_kb = next(int(line.split()[1]) for line in status if line.startswith("VmHWM:"))
    print(json.dumps({"error": error, "load_cpu_s": cpu_s, "load_wall_s": wall_s,
                      "process_cpu_s": usage.ru_utime + usage.ru_stime, "ru_maxrss_kb": usage.ru_maxrss,
                      "peak_rss_kb": hwm_kb}))
""")


def load_in_child(path) -> dict:
    """load_yaml_file(path) in a fresh interpreter (own session, whole tree stopped afterwards)."""
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, start_new_session=True)
    try:
        out, err = child.communicate(timeout=300)     # a generous bound that ends on the child's exit
    finally:
        stop_process_tree(child)
    assert child.returncode == 0, f"the loading child died (rc {child.returncode}): {err[-2000:]}"
    return json.loads(out.strip().splitlines()[-1])


def assert_refused_cheaply(report: dict, expected: str):
    assert report["error"] is not None and expected in report["error"], report
    assert len(report["error"]) < MESSAGE_LIMIT, report
    assert report["load_cpu_s"] < LOAD_CPU_LIMIT_S, report
    # VmHWM, the peak of this interpreter's own memory: Linux carries ru_maxrss across exec, so a child forked from a
    # big pytest process reports at least the parent's RSS at the fork
    assert report["peak_rss_kb"] < MAX_RSS_LIMIT_KB, report


def test_the_c_loader_is_used_when_pyyaml_has_it():
    assert SAFE_LOADER is (yaml.CSafeLoader if yaml.__with_libyaml__ else yaml.SafeLoader)


def test_alias_bomb_is_refused_at_once(tmp_path):
    path = tmp_path / "laughs.yaml"
    path.write_text(BILLION_LAUGHS)
    assert 400 < len(BILLION_LAUGHS) < 1000
    assert_refused_cheaply(load_in_child(path), "aliases expand to more than")


def test_50_mb_file_is_refused_before_reading(tmp_path):
    path = tmp_path / "big.yaml"
    with path.open("w") as handle:      # sparse: 50 MB by its size, no disk written
        handle.truncate(50 * 2 ** 20)
    assert_refused_cheaply(load_in_child(path), f"more than the limit of {MAX_YAML_BYTES}")


def test_deep_flow_nesting_is_refused_not_a_segfault(tmp_path):
    # libyaml's scanner is quadratic in the flow depth and its C composer recurses per level (segfault at ~1e5)
    path = tmp_path / "deep.yaml"
    path.write_text("[" * 1_000_000)
    assert_refused_cheaply(load_in_child(path), "nested deeper than")


def test_deep_block_nesting_is_refused(tmp_path):
    path = tmp_path / "deep_block.yaml"
    path.write_text("".join(" " * depth + "- \n" for depth in range(200)))
    with pytest.raises(ConfigError, match="nested deeper than 64 levels"):
        load_yaml_file(path)


def test_recursive_alias_is_refused(tmp_path):
    path = tmp_path / "loop.yaml"
    path.write_text("a: &a [1, *a]\n")
    with pytest.raises(ConfigError, match=r"loop.yaml: recursive YAML alias \*a"):
        load_yaml_file(path)


def test_a_few_aliases_and_merge_keys_still_load(tmp_path):
    path = tmp_path / "anchors.yaml"
    path.write_text("base: &base {kp: 1.0, kd: [1, 2]}\ncopy: *base\nmerged: {<<: *base, ki: 3}\n")
    data = load_yaml_file(path)
    assert data["copy"] == {"kp": 1.0, "kd": [1, 2]} and data["merged"]["ki"] == 3 and data["merged"]["kp"] == 1.0


@pytest.mark.parametrize("kind, expected", [("dir", "is a directory"), ("fifo", "is a FIFO"),
                                            ("device", "is a device")])
def test_not_a_regular_file_is_refused_naming_the_path(tmp_path, kind, expected):
    if kind == "dir":
        path = tmp_path / "configs.yaml"
        path.mkdir()
    elif kind == "fifo":
        path = tmp_path / "pipe.yaml"
        os.mkfifo(path)             # opening it would wait for a writer
    else:
        path = "/dev/zero"          # reading it would never end
    with pytest.raises(ConfigError) as error:
        load_yaml_file(path, what="scenario file")
    assert str(error.value).startswith(f"{path}: the scenario file {expected}, not a regular file")


@pytest.mark.parametrize("content, expected", [
    (b"a: \xff\xfe\n", "not UTF-8 text"),
    (b"a: " + b"1" * 6000 + b"\n", "invalid YAML value"),       # Python's int() refuses > 4300 digits
    (b"a: [1\n", "invalid YAML"),
    (b"a: 1\n---\nb: 2\n", "invalid YAML"),
    (b"a: !!python/object/apply:os.system ['true']\n", "invalid YAML"),     # plain types only
])
def test_bad_content_is_a_config_error(tmp_path, content, expected):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    with pytest.raises(ConfigError, match=expected) as error:
        load_yaml_file(path)
    assert str(error.value).startswith(str(path)) and len(str(error.value)) < MESSAGE_LIMIT


def test_missing_and_empty_files(tmp_path):
    with pytest.raises(ConfigError, match="nope.yaml: no such file"):
        load_yaml_file(tmp_path / "nope.yaml")
    (tmp_path / "empty.yaml").write_text("")
    assert load_yaml_file(tmp_path / "empty.yaml") is None
    with pytest.raises(ConfigError, match="no such file"):  # a file used as a folder
        load_yaml_file(tmp_path / "empty.yaml" / "x.yaml")


def test_load_yaml_config_goes_through_the_safe_loader(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("[1, 2]\n")
    with pytest.raises(ConfigError, match="expected a mapping at the top level"):
        load_yaml_config(Small, path, "section")
    path.write_text(BILLION_LAUGHS)
    with pytest.raises(ConfigError, match="aliases expand"):
        load_yaml_config(Small, path)


@pytest.mark.parametrize("value", ["x" * 200_000, ["x" * 1000] * 1000, {f"k{i}": i for i in range(10_000)},
                                   10 ** 5000, b"\0" * 100_000],
                         ids=["long_str", "long_list", "big_dict", "huge_int", "long_bytes"])
def test_short_repr_is_short(value):
    text = short_repr(value)
    assert len(text) <= 200 and text


def test_short_repr_of_a_self_referencing_value():
    loop = []
    loop.append(loop)
    assert len(short_repr(loop)) <= 200


def test_config_errors_quote_a_huge_value_briefly():
    for mapping in ({"gain": "x" * 200_000}, {"gain": ["x" * 1000] * 1000}, {"x" * 200_000: 1},
                    {1: "a", "b": 2}):     # keys of mixed types: still a message, not a TypeError
        with pytest.raises(ConfigError) as error:
            load_config(Small, mapping, "huge.yaml")
        assert len(str(error.value)) < MESSAGE_LIMIT and str(error.value).startswith("huge.yaml")


@pytest.mark.parametrize("name", ["milk1", "a", "A_b_9", "x" * 64], ids=["milk1", "a", "mixed", "64_chars"])
def test_plain_names_pass(name):
    assert check_name(name, "name", "s.yaml") == name


@pytest.mark.parametrize("name", ["../../etc/passwd", "", "x" * 65, "x" * 200_000, "mug 2", "mug.2", "müg",
                                  "a\nb", 7, None, ["a"]],
                         ids=["path", "empty", "65_chars", "200_kB", "space", "dot", "non_ascii", "newline", "int",
                              "none", "list"])
def test_other_names_are_refused(name):
    with pytest.raises(ConfigError) as error:
        check_name(name, "obstacles[1].name", "s.yaml")
    message = str(error.value)
    assert message.startswith("s.yaml: field 'obstacles[1].name'") and "not a valid name" in message
    assert len(message) < MESSAGE_LIMIT


@pytest.mark.parametrize("seed", [0, 1, 2 ** 32 - 1])
def test_seeds_in_range_pass(seed):
    assert check_seed(seed, "seed", "s.yaml") == seed


@pytest.mark.parametrize("seed", [-1, 2 ** 32, 10 ** 5000, True, 1.5, "3", None],
                         ids=["minus_1", "2_pow_32", "huge", "bool", "float", "str", "none"])
def test_seeds_out_of_range_are_refused(seed):
    with pytest.raises(ConfigError, match=r"s.yaml: field 'seed': seed must be an integer in \[0, 2\*\*32\)") as error:
        check_seed(seed, "seed", "s.yaml")
    assert len(str(error.value)) < MESSAGE_LIMIT
