"""Simulation.write_vtk: the files read back by VTK itself (Kitware's `vtk` wheel from PyPI,
the library ParaView is built on) and compared with the in-memory fields, bit for bit.

The collection `run.pvd` is a plain XML list of the frames, so it is read with ElementTree and
each file it names is opened with VTK's reader."""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from capsule_lbm import Simulation

vtk_xml = pytest.importorskip("vtkmodules.vtkIOXML")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402


def read_vtk(reader_class, path):
    """The data set of a VTK XML file, read with VTK; fails on a reader error."""
    reader = reader_class()
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0, f"VTK could not read {path}"
    return reader.GetOutput()


def point_arrays(data):
    """The point arrays of a VTK data set by name, as numpy arrays."""
    pd = data.GetPointData()
    return {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}


def lattice(array, shape):
    """A VTK point array (x fastest) as an array indexed [x, y, z, component...]."""
    nx, ny, nz = shape
    a = array.reshape((nz, ny, nx) + array.shape[1:])
    return np.ascontiguousarray(np.swapaxes(a, 0, 2))


# Phase field on (viscosity ratio 2, φ marking fluid B), so φ is written as well.
SCENE = {"scene": "shear", "shape": "sphere", "radius": 3, "domain": [12, 8, 12], "G": 0.2, "Re": 0.05,
         "nu": 0.1, "mesh_level": 1, "viscosity_ratio": 2.0, "interior_marker": "phase_field",
         "equilibration_steps": 0, "threads": 1}


def vertex_areas(points, triangles):
    p, q, r = (points[triangles[:, k]] for k in range(3))
    area = 0.5 * np.linalg.norm(np.cross(q - p, r - p), axis=1)
    out = np.zeros(len(points))
    for k in range(3):
        np.add.at(out, triangles[:, k], area / 3)
    return out


def test_vtk_files_read_back_equal_the_fields(tmp_path):
    sim = Simulation(SCENE)
    rest = vertex_areas(sim.vertices(), sim.triangles())
    sim.step(0.02)
    paths = sim.write_vtk(tmp_path, 5)
    assert [os.path.basename(p) for p in paths] == ["fluid_000005.vti", "membrane_000005.vtp"]

    image = read_vtk(vtk_xml.vtkXMLImageDataReader, paths[0])
    shape = sim.field_shape
    assert image.GetDimensions() == shape
    assert image.GetOrigin() == (0.0, 0.0, 0.0) and image.GetSpacing() == (1.0, 1.0, 1.0)
    fluid = point_arrays(image)
    assert sorted(fluid) == ["p", "phi", "u"]
    assert np.array_equal(lattice(fluid["u"], shape), sim.velocity())  # bit for bit
    assert np.array_equal(lattice(fluid["p"], shape), sim.pressure())
    assert np.array_equal(lattice(fluid["phi"], shape), sim.phi())
    assert np.abs(sim.velocity()).max() > 1e-4  # the walls have set the fluid moving

    mesh = read_vtk(vtk_xml.vtkXMLPolyDataReader, paths[1])
    assert np.array_equal(vtk_to_numpy(mesh.GetPoints().GetData()), sim.vertices())
    polys = vtk_to_numpy(mesh.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    assert np.array_equal(polys, sim.triangles())
    membrane = point_arrays(mesh)
    expected = vertex_areas(sim.vertices(), sim.triangles().astype(np.int64)) / rest - 1
    assert np.allclose(membrane["area_strain"], expected, rtol=0, atol=1e-12)
    assert np.abs(expected).max() > 1e-6  # the shear has deformed the membrane
    force = membrane["force"]
    assert force.shape == sim.vertices().shape and np.abs(force).max() > 0
    assert abs(force.sum(axis=0)).max() < 1e-9 * abs(force).max() * len(force)  # internal forces sum to 0

    t5 = sim.time
    sim.step(0.02)
    sim.write_vtk(tmp_path, 6)
    frames = ET.parse(tmp_path / "run.pvd").getroot().find("Collection").findall("DataSet")
    assert [(d.get("timestep"), d.get("part"), d.get("file")) for d in frames] == [
        (repr(t5), "0", "fluid_000005.vti"), (repr(t5), "1", "membrane_000005.vtp"),
        (repr(sim.time), "0", "fluid_000006.vti"), (repr(sim.time), "1", "membrane_000006.vtp")]
    for d in frames:
        reader = vtk_xml.vtkXMLImageDataReader if d.get("file").endswith(".vti") else vtk_xml.vtkXMLPolyDataReader
        assert read_vtk(reader, tmp_path / d.get("file")).GetNumberOfPoints() > 0


def test_write_vtk_errors_name_the_index_and_the_path(tmp_path):
    sim = Simulation(SCENE)
    with pytest.raises(ValueError, match="`index` = -1"):
        sim.write_vtk(tmp_path, -1)
    with pytest.raises(ValueError, match="`index` = 1000000"):
        sim.write_vtk(tmp_path, 1_000_000)
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OSError, match=str(blocker / "vtk")):
        sim.write_vtk(blocker / "vtk", 0)
