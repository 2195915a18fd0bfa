"""The packaged FMU binaries load on old Linux systems and carry no debug data.

`slosh fmu` links them against glibc 2.17 with cargo-zigbuild (installed by requirements.txt) and
builds them with the `fmu` profile (no debug data, no symbol table). This test reads what each
binary needs from its ELF header: the glibc symbol versions (section .gnu.version_r) and its
sections, so that a build that silently fell back to this machine's glibc fails here.
"""

import os
import struct
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FMUS = {
    "slosh_tank": Path(os.environ.get("SLOSH_FMU", ROOT / "fmu" / "slosh_tank.fmu")),
    "slosh_support": ROOT / "fmu" / "slosh_support.fmu",
}
SHT_GNU_VERNEED = 0x6FFFFFFE
GLIBC = (2, 17)


def section_headers(elf: bytes) -> list:
    """(name, type, offset, size, link) of every section of a little-endian ELF64 file, in order
    (`link` is the index of a related section, e.g. a version table's string table)."""
    assert elf[:4] == b"\x7fELF" and elf[4] == 2 and elf[5] == 1, "a little-endian ELF64 file"
    (shoff,) = struct.unpack_from("<Q", elf, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", elf, 0x3A)
    raw = [struct.unpack_from("<IIQQQQII", elf, shoff + i * shentsize) for i in range(shnum)]
    names_at = raw[shstrndx][4]
    return [(c_string(elf, names_at + h[0]), h[1], h[4], h[5], h[6]) for h in raw]


def c_string(elf: bytes, at: int) -> str:
    return elf[at : elf.index(b"\0", at)].decode()


def needed_versions(elf: bytes) -> set:
    """Every version a binary needs from its libraries, e.g. {"GLIBC_2.14", "GLIBC_2.2.5"}."""
    headers = section_headers(elf)
    verneed = [h for h in headers if h[1] == SHT_GNU_VERNEED]
    assert len(verneed) == 1, "one .gnu.version_r section"
    _, _, offset, _, link = verneed[0]
    strings = headers[link][2]
    versions = set()
    entry = offset
    while True:
        _, count, _, aux, following = struct.unpack_from("<HHIII", elf, entry)
        at = entry + aux
        for _ in range(count):
            _, _, _, name, after = struct.unpack_from("<IHHII", elf, at)
            versions.add(c_string(elf, strings + name))
            at += after
        if following == 0:
            return versions
        entry += following


def binary(identifier: str) -> bytes:
    fmu = FMUS[identifier]
    if not fmu.exists():
        pytest.fail(f"{fmu} is missing: run `slosh fmu` (as .ci/run does) before the Python tests")
    with zipfile.ZipFile(fmu) as z:
        return z.read(f"binaries/linux64/{identifier}.so")


@pytest.mark.parametrize("identifier", sorted(FMUS))
def test_the_binary_loads_on_glibc_2_17(identifier):
    versions = needed_versions(binary(identifier))
    glibc = [v for v in versions if v.startswith("GLIBC_")]
    assert glibc, f"{identifier}.so needs no glibc version at all: {sorted(versions)}"
    newest = max(tuple(int(p) for p in v[len("GLIBC_") :].split(".")) for v in glibc)
    assert newest <= GLIBC, (
        f"{identifier}.so needs GLIBC_{'.'.join(map(str, newest))}, newer than 2.17: it was built for this "
        "machine's glibc (slosh fmu found no cargo-zigbuild; pip install -r tests/python/requirements.txt)"
    )


@pytest.mark.parametrize("identifier", sorted(FMUS))
def test_the_binary_carries_no_debug_data(identifier):
    elf = binary(identifier)
    names = [h[0] for h in section_headers(elf)]
    assert not [n for n in names if n.startswith(".debug")], f"{identifier}.so has debug sections: {names}"
    assert ".symtab" not in names, f"{identifier}.so keeps its symbol table"
    assert ".dynsym" in names, "the exported FMI functions"
    assert len(elf) < 4_000_000, f"{identifier}.so is {len(elf)} bytes"


def test_the_reader_sees_a_native_binarys_glibc():
    """The reader itself, on a binary built for this machine: Python's own interpreter needs glibc
    symbols, and at least the base version GLIBC_2.2.5 of x86-64."""
    import sys

    elf = Path(os.path.realpath(sys.executable)).read_bytes()
    versions = needed_versions(elf)
    assert any(v.startswith("GLIBC_2.") for v in versions), sorted(versions)
