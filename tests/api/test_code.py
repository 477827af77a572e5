"""`POST /api/code` (a scene's OpenGL program) and `POST /api/code/read` (a program's scene)."""

from __future__ import annotations

import json
from pathlib import Path

from fastapi.testclient import TestClient

from lightlab.code import write_program
from lightlab.scene import parse_scene

from .conftest import assert_error

ROOT = Path(__file__).resolve().parents[2]
SCENE = json.loads((ROOT / "tests" / "conformance" / "scenes" / "15-light-frame-model.json").read_text())


def test_a_scene_gets_its_program_with_the_path_of_each_number(client: TestClient) -> None:
    response = client.post("/api/code", json=SCENE)
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["code"] == write_program(parse_scene(SCENE)).text
    lines = body["code"].split("\n")
    for n in body["numbers"]:
        float(lines[n["line"] - 1][n["start"]:n["end"]])  # each span is a number
    assert {n["path"] for n in body["numbers"]} >= {"lights.0.spot_cutoff", "camera.fovy", "viewport.width"}
    assert [f["label"] for f in body["folds"]] == ["the lab's shapes (lab_sphere, lab_plane): the scene format's "
                                                   "tessellations, as loops"]


def test_a_program_reads_back_into_its_scene(client: TestClient) -> None:
    code = client.post("/api/code", json=SCENE).json()["code"]
    response = client.post("/api/code/read", content=code, headers={"Content-Type": "text/plain"})
    assert response.status_code == 200, response.text
    assert response.json()["scene"] == parse_scene(SCENE).model_dump(mode="json")


def test_what_the_reader_cannot_take_is_named_by_its_line(client: TestClient) -> None:
    response = client.post("/api/code/read", content="glEnable(GL_LIGHTING);\nglBegin(GL_TRIANGLES);\n",
                           headers={"Content-Type": "text/plain"})
    error = assert_error(response, 422, path="line 2", contains="glBegin is not in the subset")
    assert error["message"].startswith("line 2: ")
    assert_error(client.post("/api/code/read", content=b"\xff\xfe", headers={"Content-Type": "text/plain"}), 400,
                 contains="not UTF-8")
    bad_scene = "glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 95.0);"
    assert_error(client.post("/api/code/read", content=bad_scene, headers={"Content-Type": "text/plain"}), 422,
                 path="lights[0].spot_cutoff", contains="must be in [0, 90] or exactly 180")


def test_a_bad_scene_gets_no_program(client: TestClient) -> None:
    assert_error(client.post("/api/code", json={**SCENE, "lights": [{"spot_cutoff": 95}]}), 422,
                 path="lights[0].spot_cutoff")
    assert_error(client.post("/api/code", json={**SCENE, "objects": [{"mesh": {"asset": "nothing"}}]}), 422,
                 path="objects[0].mesh.asset")
