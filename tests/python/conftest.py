"""Fixtures of the FMU tests: the FMU file, its model description, one extracted copy, and a
factory for instances that are freed after each test."""

from __future__ import annotations

import pytest
import fmpy

import ftsta


@pytest.fixture(scope="session")
def fmu_path():
    try:
        return ftsta.fmu_file()
    except FileNotFoundError as e:
        pytest.fail(str(e), pytrace=False)


@pytest.fixture(scope="session")
def md(fmu_path):
    return fmpy.read_model_description(str(fmu_path))


@pytest.fixture(scope="session")
def unzipdir(fmu_path, tmp_path_factory):
    return fmpy.extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("fmu")))


@pytest.fixture
def new_instance(md, unzipdir):
    """new_instance(name=..., logging_on=..., instantiate=...) -> ftsta.Instance, freed at the
    end of the test."""
    made = []

    def make(**kwargs):
        instance = ftsta.Instance(md, unzipdir, **kwargs)
        made.append(instance)
        return instance

    yield make
    for instance in made:
        if instance.slave.component is not None:
            instance.free()
