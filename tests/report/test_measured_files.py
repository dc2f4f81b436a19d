"""Measured data files: UFF dataset 58 through pyuff, FRF and peaks CSV, peak picking."""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.measured import (
    MeasuredDataError,
    pick_peak,
    read_csv,
    read_measured,
    read_uff58,
    write_frf_csv,
    write_uff58,
)

from .conftest import LATHE_MEASURED
from .uff_sets import dataset, write


def test_uff58_written_by_pyuff_round_trips(tmp_path):
    path = tmp_path / "hammer.uff"
    first = dataset()
    second = dataset(rsp_ent_name="M3", rsp_node=3, rsp_dir=-3)  # a −Z sensor
    write(path, [first, second])
    data = read_uff58(path)
    assert data.format == "uff58"
    assert data.channels == (("M2", "y"), ("M3", "z"))
    m2, m3 = data.frfs
    assert m2.quantity == "receptance" and m2.unit == "mm/N"
    np.testing.assert_allclose(m2.frequency_hz, first["x"])
    np.testing.assert_allclose(m2.complex_values, 1e-3 * first["data"], rtol=1e-10)
    np.testing.assert_allclose(m3.complex_values, -1e-3 * second["data"], rtol=1e-10)


def test_own_uff_and_csv_writers_round_trip(tmp_path, perturbed_frfs):
    for path, reader, writer in (
        (tmp_path / "m.uff", read_uff58, write_uff58),
        (tmp_path / "m.csv", read_csv, write_frf_csv),
    ):
        writer(path, perturbed_frfs)
        back = reader(path)
        assert back.channels == tuple(f.key for f in perturbed_frfs)
        for a, b in zip(back.frfs, perturbed_frfs, strict=True):
            assert a.quantity == "receptance"
            np.testing.assert_allclose(a.frequency_hz, b.frequency_hz, rtol=1e-10)
            np.testing.assert_allclose(a.complex_values, b.complex_values, rtol=1e-9, atol=1e-20)


def test_csv_frf_units_and_phase_in_radians(tmp_path):
    path = tmp_path / "frf.csv"
    path.write_text(
        "# hammer test\n"
        "frequency [Hz];M1.y magnitude [mm/N];M1.y phase [rad];M4.x magnitude [um]\n"
        "1;0.001;0;2\n2;0.003;1.5707963267948966;5\n3;0.002;3.141592653589793;1\n"
    )
    data = read_measured(path)
    m1, m4 = data.frfs
    np.testing.assert_allclose(m1.magnitude, [1e-6, 3e-6, 2e-6])
    np.testing.assert_allclose(m1.phase_deg, [0.0, 90.0, 180.0])
    assert m4.quantity == "displacement" and m4.phase_deg is None and m4.axis == "x"
    peaks = data.displacement_peaks(force_n=100.0)
    assert peaks[0].frequency_hz == pytest.approx(2.0 + 1 / 6)  # parabola through 3 points
    assert peaks[0].amplitude == pytest.approx(100.0 * (3.0 + 0.5 / 6 - 1.5 / 36) * 1e-6)
    assert peaks[1].frequency_hz == pytest.approx(2.0 - 1 / 14)  # displacement: no force
    assert peaks[1].amplitude == pytest.approx((5.0 + 0.5 / 14 - 3.5 / 196) * 1e-6)


def test_accelerance_is_turned_into_displacement(tmp_path):
    path = tmp_path / "acc.csv"
    omega = 2 * np.pi * np.array([1.0, 2.0, 4.0])
    rows = "\n".join(f"{f},{a}" for f, a in zip([1.0, 2.0, 4.0], omega**2 * 1e-6, strict=True))
    path.write_text("frequency [Hz],M1.y magnitude [m/s^2/N]\n0,0\n" + rows + "\n")
    freq, disp = read_csv(path).frfs[0].displacement(force_n=10.0)
    np.testing.assert_allclose(freq, [1.0, 2.0, 4.0])  # 0 Hz dropped
    np.testing.assert_allclose(disp, 1e-5)


def test_lathe_peaks_file_holds_table_1():
    data = read_measured(LATHE_MEASURED)
    assert data.format == "csv-peaks"
    assert data.channels == (("M1", "y"), ("M2", "y"), ("M3", "y"), ("M4", "y"))
    np.testing.assert_allclose([p.frequency_hz for p in data.peaks], [5.3, 5.25, 6.0, 5.6])
    np.testing.assert_allclose(
        [p.amplitude for p in data.peaks], [0.179e-3, 0.159e-3, 0.178e-3, 0.188e-3]
    )


def test_pick_peak_interpolates_a_parabola_exactly():
    f = np.linspace(0.0, 10.0, 11)
    y = 5.0 - (f - 4.3) ** 2
    peak = pick_peak(f, y)
    assert peak.interpolated
    assert peak.frequency_hz == pytest.approx(4.3) and peak.amplitude == pytest.approx(5.0)
    edge = pick_peak(f, f)  # rising to the end: no interior maximum
    assert not edge.interpolated and edge.frequency_hz == 10.0
    assert pick_peak(f, y, band_hz=(6.0, 10.0)).frequency_hz == 6.0
    with pytest.raises(ValueError, match="no sample in the frequency band"):
        pick_peak(f, y, band_hz=(20.0, 30.0))


BAD_CSV = [
    ("", "", "no header line"),
    ("time [s],M1.y magnitude [m]\n0,1\n", "line 1", "unrecognised header"),
    ("frequency [Hz],M1.q magnitude [m]\n", "line 1, column 'M1.q magnitude [m]'", "expected"),
    (
        "frequency [Hz],M1.y magnitude [kg]\n1,1\n2,2\n3,1\n",
        "line 1, column 'M1.y magnitude [kg]'",
        "is not one of",
    ),
    (
        "frequency [Hz],M1.y magnitude [m]\n1,1\n2,x\n3,1\n",
        "line 3, column 'M1.y magnitude [m]'",
        "not a number: 'x'",
    ),
    (
        "frequency [Hz],M1.y magnitude [m]\n1,1\n1,2\n3,1\n",
        "line 3, column 'frequency [Hz]'",
        "increase strictly",
    ),
    ("frequency [Hz],M1.y magnitude [m]\n1,1\n2\n3,1\n", "line 3", "expected 2 values, got 1"),
    ("frequency [Hz],M1.y magnitude [m]\n1,1\n", "", "at least 3 rows"),
    ("mount,peak frequency [Hz]\nM1,5\nM1,6\n", "line 3", "again"),
    ("mount,axis,peak frequency [Hz]\nM1,w,5\n", "line 2, column 'axis'", "x, y or z"),
    (
        "mount,peak amplitude [m/s^2/N]\nM1,5\n",
        "line 1, column 'peak amplitude [m/s^2/N]'",
        "displacement or receptance",
    ),
    ("mount,colour\nM1,red\n", "line 1, column 'colour'", "unknown column"),
]


@pytest.mark.parametrize(("text", "where", "message"), BAD_CSV)
def test_bad_csv_files_name_file_line_and_column(tmp_path, text, where, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(MeasuredDataError) as caught:
        read_measured(path)
    err = caught.value
    assert err.file == str(path) and err.field == where
    assert message in err.message
    assert str(err).startswith(f"{path}: ")


def test_bad_uff_files(tmp_path):
    missing = tmp_path / "none.uff"
    with pytest.raises(MeasuredDataError, match="file not found"):
        read_uff58(missing)
    junk = tmp_path / "junk.uff"
    junk.write_text("not a universal file\n")
    with pytest.raises(MeasuredDataError, match="no dataset 58"):
        read_uff58(junk)
    rotation = tmp_path / "rot.uff"
    write(rotation, [dataset(rsp_dir=5)])
    with pytest.raises(MeasuredDataError, match=r"dataset 1 \(type 58\): response direction 5"):
        read_uff58(rotation)
    twice = tmp_path / "twice.uff"
    write(twice, [dataset(), dataset()])
    with pytest.raises(MeasuredDataError, match=r"channel M2\.y again"):
        read_uff58(twice)
    with pytest.raises(MeasuredDataError, match=r"unknown kind of measured data file '\.xlsx'"):
        read_measured(tmp_path / "data.xlsx")
