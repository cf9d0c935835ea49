"""Who made a change is logged as they say (the dashboard says so in a header, a bare API call is
``api``, anything else is refused), and /docs is Swagger UI from the console's own files."""

from __future__ import annotations

import re

from fastapi.testclient import TestClient


def last_entry(client: TestClient) -> dict[str, object]:
    entries = client.get("/api/params/log").json()["entries"]
    assert entries
    entry: dict[str, object] = entries[-1]
    return entry


def test_changes_are_logged_by_who_made_them(client: TestClient, auth: dict[str, str]) -> None:
    try:
        assert client.put("/api/params", json={"base_ramp_height": 50}, headers=auth).is_success
        assert last_entry(client)["by"] == "api"  # a bare call
        dashboard = {**auth, "X-Maps-Client": "dashboard"}
        assert client.put("/api/params", json={"base_ramp_height": 60}, headers=dashboard)
        assert last_entry(client)["by"] == "dashboard"
        assert client.post("/api/params/reset", headers=dashboard).is_success
        assert last_entry(client)["by"] == "dashboard reset"
        bad = client.put(
            "/api/params", json={"base_ramp_height": 70}, headers={**auth, "X-Maps-Client": "me"}
        )
        assert bad.status_code == 422
        assert "X-Maps-Client" in bad.json()["detail"]
        assert last_entry(client)["by"] == "dashboard reset"  # nothing applied
    finally:
        client.post("/api/params/reset", headers=auth)


def test_docs_are_served_from_local_assets(client: TestClient) -> None:
    page = client.get("/docs")
    assert page.status_code == 200
    assets = re.findall(r"""(?:src|href)=["']([^"']+)["']""", page.text)
    scripts = [a for a in assets if a.endswith((".js", ".css"))]
    assert len(scripts) >= 2
    for asset in assets:
        assert asset.startswith("/"), f"/docs loads {asset} from elsewhere"
        assert client.get(asset).status_code == 200, asset
    assert client.get("/redoc").status_code == 404  # ReDoc would need a CDN
