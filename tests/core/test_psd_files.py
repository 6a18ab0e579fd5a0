"""Size distributions as instruments write them: every quirk read to the same distribution as
the canonical CSV, and files that cannot be read refused with the file, line and what was
expected."""

import numpy as np
import pytest

from powderbreak import psd, psd_files
from powderbreak.errors import ParameterError
from powderbreak.psd_files import read_size_distribution

RADII = np.geomspace(5e-6, 5e-4, 31)
EDGES_UM = 2e6 * psd.bin_edges(RADII)            # class edges (µm), geometric
Y = psd.lognormal_volume(RADII, 2e-4, 1.6)
Y = Y / Y.sum()
CUM = np.cumsum(Y)


def _write(tmp_path, name, text, encoding="utf-8"):
    path = tmp_path / name
    path.write_bytes(text.encode(encoding))
    return path


def _comma(x):
    return f"{x:.12g}".replace(".", ",")


QUIRKS = {
    "malvern_bom_header_lines": lambda: (
        "\ufeffSample Name:,Batch 42\nMeasurement Date:,14/12/2026 10:00\nObscuration (%):,8.1\n\n"
        "Size Classes (μm),Volume Density (%)\n"
        + "".join(f"{d:.12g},{100 * y:.12g}\n" for d, y in zip(EDGES_UM[1:], Y)), "utf-8"),
    "helos_semicolon_decimal_comma_cp1252": lambda: (
        "HELOS (H1234);R4\nProduct;IF-3\n\nx0/µm;Q3/%\n"
        + "".join(f"{_comma(d)};{_comma(100 * c)}\n" for d, c in zip(EDGES_UM[1:], CUM)), "cp1252"),
    "bounds_volume_in": lambda: (
        "Size Low (µm);Size High (µm);Volume In %\n"
        + "".join(f"{_comma(lo)};{_comma(hi)};{_comma(100 * y)}\n"
                  for lo, hi, y in zip(EDGES_UM[:-1], EDGES_UM[1:], Y)), "utf-8"),
    "midpoints": lambda: (
        "Midpoint (um),Volume Density (%)\n"
        + "".join(f"{np.sqrt(lo * hi):.12g},{100 * y:.12g}\n"
                  for lo, hi, y in zip(EDGES_UM[:-1], EDGES_UM[1:], Y)), "utf-8"),
    "q3lg_density_per_decade": lambda: (
        "xu/µm\txo/µm\tq3lg\n"
        + "".join(f"{lo:.12g}\t{hi:.12g}\t{y / np.log10(hi / lo):.12g}\n"
                  for lo, hi, y in zip(EDGES_UM[:-1], EDGES_UM[1:], Y)), "utf-8"),
    "oversize_decreasing_tabs": lambda: (
        "Size (µm)\tVolume Above %\n"
        + "".join(f"{d:.12g}\t{100 * (1 - c):.12g}\n"
                  for d, c in reversed(list(zip(EDGES_UM[1:], CUM)))), "utf-8"),
    "millimetres_cumulative_with_footer": lambda: (
        "Size (mm),Cumulative (%)\n"
        + "".join(f"{d / 1000:.12g},{100 * c:.12g}\n" for d, c in zip(EDGES_UM[1:], CUM))
        + "\nSpan,1.23\n", "utf-8"),
    # Mastersizer 3000's export with the result transposed: sizes in one row, values in the next
    "mastersizer_transposed": lambda: (
        "Sample Name,Batch 42\nMeasurement Date and Time,14/12/2026 10:00\nResult Units,Volume\n"
        "\nSize Classes (µm)," + ",".join(f"{d:.12g}" for d in EDGES_UM[1:])
        + "\nVolume Density (%)," + ",".join(f"{100 * y:.12g}" for y in Y) + "\n", "utf-8"),
    # one record per measurement, the size classes as the column headers; two replicates
    "mastersizer_records_sizes_as_headers": lambda: (
        "Sample Name,Measurement Date and Time," + ",".join(f"{d:.12g}" for d in EDGES_UM[1:])
        + "\nBatch 42 (1),14/12/2026 10:00," + ",".join(f"{100 * y * 1.01:.12g}" for y in Y)
        + "\nBatch 42 (2),14/12/2026 10:02," + ",".join(f"{100 * y * 0.99:.12g}" for y in Y)
        + "\n", "utf-8"),
    # a comma-separated table under a note that holds a ';'
    "comma_table_semicolon_in_a_comment": lambda: (
        "Operator: J. Smith; lot 5, sieved\nSize (µm),Volume Density (%)\n"
        + "".join(f"{d:.12g},{100 * y:.12g}\n" for d, y in zip(EDGES_UM[1:], Y)), "utf-8"),
    # Excel's "Unicode text": UTF-16 with a byte-order mark, tab-separated
    "utf16_unicode_text": lambda: (
        "Size Classes (µm)\tVolume Density (%)\n"
        + "".join(f"{d:.12g}\t{100 * y:.12g}\n" for d, y in zip(EDGES_UM[1:], Y)), "utf-16"),
    # Sympatec HELOS: a long table printed in two blocks of (x0, Q3) pairs side by side
    "sympatec_side_by_side_pairs": lambda: (
        "HELOS (H1234);R4\n\nx0/µm;Q3/%;x0/µm;Q3/%\n"
        + "".join(f"{_comma(EDGES_UM[1 + i])};{_comma(100 * CUM[i])};"
                  + (f"{_comma(EDGES_UM[17 + i])};{_comma(100 * CUM[16 + i])}" if 16 + i < 31
                     else ";") + "\n" for i in range(16)), "cp1252"),
}


@pytest.mark.parametrize("name", QUIRKS)
def test_instrument_exports_read_like_the_canonical_csv(name, tmp_path):
    text, encoding = QUIRKS[name]()
    path = _write(tmp_path, f"{name}.csv", text, encoding)
    got = psd_files.read_laser_diffraction(path, RADII)
    # same classes as the scene: exact up to the 12 digits written
    np.testing.assert_allclose(got, Y, atol=1e-9)
    m = read_size_distribution(path)
    assert m.percentile(0.5) == pytest.approx(2e-4, rel=0.02)       # d50 of the lognormal
    assert "instrument" in m.form


def test_canonical_form_and_its_description(tmp_path):
    path = _write(tmp_path, "ok.csv", "size_um,volume_percent\n" + "".join(
        f"{d:.12g},{100 * y:.12g}\n" for d, y in zip(EDGES_UM[1:], Y)))
    m = read_size_distribution(path)
    assert m.form.startswith("canonical") and m.d43() == pytest.approx(
        psd.mean_diameters(RADII, psd.number_from_volume(RADII, Y))[0], rel=0.02)


@pytest.mark.parametrize("content, words", [
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not a text file"),
    ("Sample;A\nfoo;bar\n1;2\n".encode(), "line 1 reads: Sample, A"),
    ("x0/µm;Q3/%\n10;20\n20;10\n".encode(), "line 3: cumulative % falls"),
    ("Midpoint (um),Cumulative (%)\n10,50\n20,100\n".encode(), "need class bounds"),
    ("xo/µm;q3lg\n10;1\n20;1\n".encode(), "needs the lower bound"),
    ("Size (µm),Volume In %\n10,20\n10,80\n".encode(), "appears twice"),
    ("Size (µm),Volume In %\n10,20\n20\n".encode(), "line 3: expected 2 fields"),
    # decimal commas with comma separators: ambiguous, refused rather than misread
    ("Size (µm),Volume In %\n10,5,20,3\n20,5,79,7\n".encode(), "line 2: 4 fields under a header of 2"),
])
def test_unreadable_files_are_refused_with_file_and_line(content, words, tmp_path):
    path = tmp_path / "bad.csv"
    path.write_bytes(content)
    with pytest.raises(ParameterError) as err:
        read_size_distribution(path)
    assert words in str(err.value) and "bad.csv" in str(err.value)


def test_quoted_decimal_commas_in_a_comma_separated_file(tmp_path):
    """Excel writes "12,5" in quotes when the separator is a comma: one field, a decimal comma."""
    quoted = tmp_path / "quoted.csv"
    quoted.write_text('Size (µm),Volume In %\n"10,5","20,5"\n"20,5","79,5"\n', encoding="utf-8")
    points = tmp_path / "points.csv"
    points.write_text("Size (µm),Volume In %\n10.5,20.5\n20.5,79.5\n", encoding="utf-8")
    a, b = read_size_distribution(quoted), read_size_distribution(points)
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.cumulative, b.cumulative)


def test_a_size_column_of_lower_bounds_by_the_stated_convention(tmp_path):
    """A size column whose header does not say which point of the class it is reads as
    upper bounds (Malvern's and Sympatec's convention) unless size_convention says
    otherwise; values at lower bounds read with 'lower' give the distribution exactly, where
    the default shifts it one class down (d50 160 µm instead of 180 in the issue's file), and
    the form says which convention was taken and why."""
    text = "Size (µm),Volume In %\n" + "".join(f"{lo:.12g},{100 * y:.12g}\n"
                                              for lo, y in zip(EDGES_UM[:-1], Y))
    path = _write(tmp_path, "lower.csv", text)
    np.testing.assert_allclose(psd_files.read_laser_diffraction(path, RADII, size_convention="lower"),
                               Y, atol=1e-9)
    lower = read_size_distribution(path, size_convention="lower")
    upper = read_size_distribution(path)
    assert "lower bounds (by size_convention" in lower.form
    assert "upper bounds (by size_convention" in upper.form
    assert upper.percentile(0.5) < 0.95 * lower.percentile(0.5)
    stated = _write(tmp_path, "stated.csv", "x0/µm;Q3/%\n" + "".join(
        f"{_comma(d)};{_comma(100 * c)}\n" for d, c in zip(EDGES_UM[1:], CUM)), "cp1252")
    assert "(by the header)" in read_size_distribution(stated, size_convention="lower").form
    with pytest.raises(ParameterError, match="size_convention"):
        read_size_distribution(path, size_convention="centre")


def test_new_layout_messages_name_the_file_and_line_and_stay_short(tmp_path):
    """No table in any layout, and a record short of a value: the file and the line, in
    under 200 characters beside the path."""
    bad = _write(tmp_path, "notes.csv", "Sample;A\nfoo;bar\n1;2\n")
    with pytest.raises(ParameterError) as err:
        read_size_distribution(bad)
    assert str(bad) in str(err.value) and "line 1" in str(err.value)
    assert len(str(err.value)) - len(str(bad)) < 200
    short = _write(tmp_path, "records.csv", "Sample,10,20,50,100,200\nA,1,2,3,4\n")
    with pytest.raises(ParameterError, match="line 2: a record needs a number") as err:
        read_size_distribution(short)
    assert len(str(err.value)) - len(str(short)) < 200
