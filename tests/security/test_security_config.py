"""TLS, access-control and raw Zenoh settings of the bus config: the real Zenoh keys, one-line errors,
the shipped policy covering every topic, and the deploy/secure examples loading as they are."""

from __future__ import annotations

import json

import pytest
import zenoh

from bus import BusConfig, free_tcp_endpoint
from bus.config import BusConfigError, load_access_control
from bus_schemas.registry import TOPICS, key_expr
from sk8o.busargs import bus_config_data
from tests.security.conftest import example
from tests.security.pki import SECURE

SIMULATION_ONLY = {"sim/truth", "clock"}  # nobody publishes these on the real robot


def tls_keys(config: BusConfig) -> dict:
    z = config.to_zenoh()
    return json.loads(z.get_json("transport/link/tls"))


def test_tls_settings_become_zenohs_transport_link_tls_keys(pki):
    config = BusConfig.from_dict(example("robot"), pki.root)
    keys = tls_keys(config)
    certs = pki.certs.resolve()
    assert keys["root_ca_certificate"] == str(certs / "ca.pem")
    assert keys["connect_certificate"] == keys["listen_certificate"] == str(certs / "robot.pem")
    assert keys["connect_private_key"] == keys["listen_private_key"] == str(certs / "robot-key.pem")
    assert keys["enable_mtls"] is True and keys["verify_name_on_connect"] is True
    assert json.loads(config.to_zenoh().get_json("connect/endpoints")) == ["tls/127.0.0.1:7447"]


def test_the_router_example_enforces_the_shipped_policy(pki):
    data = example("router") | {"access_control": str(SECURE / "acl.json5")}
    z = BusConfig.from_dict(data, pki.root).to_zenoh()
    acl = json.loads(z.get_json("access_control"))
    assert acl["enabled"] is True and acl["default_permission"] == "deny"
    assert json.loads(z.get_json("listen/endpoints")) == ["tls/0.0.0.0:7447"]
    assert {s["id"]: s.get("cert_common_names") for s in acl["subjects"]} == {
        "robot": ["sk8o-robot"], "operator": ["sk8o-operator"],
        "safety-officer": ["sk8o-safety-officer"], "authenticated": None}


def _policy() -> dict:
    z = zenoh.Config()
    z.insert_json5("access_control", load_access_control(SECURE / "acl.json5"))
    return json.loads(z.get_json("access_control"))


def _may_publish(acl: dict, subject: str, topic: str) -> bool:
    key = zenoh.KeyExpr(key_expr(topic))
    rules = {r["id"]: r for r in acl["rules"]}
    for policy in acl["policies"]:
        if subject not in policy["subjects"]:
            continue
        for rule in map(rules.get, policy["rules"]):
            if (rule["permission"] == "allow" and "put" in rule["messages"] and "ingress" in rule["flows"]
                    and any(zenoh.KeyExpr(k).includes(key) for k in rule["key_exprs"])):
                return True
    return False


def test_every_topic_has_exactly_the_publishers_the_policy_intends():
    acl = _policy()
    publishers = {t: {s for s in ("robot", "operator", "safety-officer", "authenticated")
                      if _may_publish(acl, s, t)} for t in TOPICS}
    assert publishers.pop("cmd/estop") == {"authenticated"}
    assert publishers.pop("cmd/estop/clear") == {"robot", "safety-officer"}
    assert publishers.pop("executive/command") == {"operator"}
    assert publishers.pop("cmd/manual") == {"robot", "operator"}
    for t in SIMULATION_ONLY:
        assert publishers.pop(t) == set(), t
    # Everything else is the robot's alone; a new topic in the registry must be placed here.
    assert {t: who for t, who in publishers.items() if who != {"robot"}} == {}


@pytest.mark.parametrize("data,message", [
    ({"tls": {"root_ca": "ca.pem", "cert": "x"}}, "unknown tls setting(s) ['cert']"),
    ({"tls": {"root_ca": "missing.pem"}}, "tls.root_ca: no such file"),
    ({"tls": {"certificate": "robot.pem"}}, "tls.root_ca is required"),
    ({"tls": {"root_ca": "ca.pem", "certificate": "robot.pem"}}, "go together"),
    ({"tls": {"root_ca": "ca.pem"}}, "tls.mtls needs tls.certificate"),
    ({"tls": {"root_ca": "ca.pem", "mtls": "yes", "certificate": "robot.pem", "private_key": "robot-key.pem"}},
     "tls.mtls must be true or false"),
    ({"mode": "client", "connect": ["tls/robot:7447"]}, "needs a 'tls' section"),
    ({"mode": "router", "listen": ["tcp/0.0.0.0:7447"], "tls": {"root_ca": "ca.pem", "certificate": "router.pem",
      "private_key": "router-key.pem"}}, "listen on tls/0.0.0.0:7447 instead"),
    ({"access_control": "missing.json5"}, "access_control: no such file"),
    ({"zenoh_config": "missing.json5"}, "zenoh_config: no such file"),
    ({"rendezvous": "tcp/192.168.1.2:7448"}, "must be a fixed loopback TCP endpoint"),
    ({"tsl": {}}, "unknown bus setting(s) ['tsl']"),
])
def test_mistakes_are_one_line_errors(pki, data, message):
    with pytest.raises(BusConfigError) as err:
        BusConfig.from_dict(data, pki.certs)
    assert message in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("text,message", [
    ("{enabled: true, rulez: []}", "line 1 column 17: unknown field `rulez`"),
    ("{access_control: {enabled: true}}", "unknown field `access_control`"),
    ("{enabled: false}", "'enabled' is not true"),
    ("not json5 at all", "line 1 column 1"),
])
def test_a_bad_access_control_file_is_a_one_line_error(tmp_path, text, message):
    path = tmp_path / "acl.json5"
    path.write_text(text)
    with pytest.raises(BusConfigError) as err:
        BusConfig(mode="router", access_control=path)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_raw_zenoh_config_adds_settings_but_may_not_override_the_bus_config(tmp_path):
    raw = tmp_path / "extra.json5"
    raw.write_text("{ queries_default_timeout: 1234 }")
    z = BusConfig(zenoh_config=raw).to_zenoh()
    assert json.loads(z.get_json("queries_default_timeout")) == 1234
    assert json.loads(z.get_json("mode")) == "peer"
    raw.write_text('{ mode: "router", listen: { endpoints: ["tcp/0.0.0.0:7447"] } }')
    with pytest.raises(BusConfigError, match="sets mode, listen/endpoints: say that in the bus config"):
        BusConfig(zenoh_config=raw)
    raw.write_text("{ bogus: 1 }")
    with pytest.raises(BusConfigError, match="unknown field `bogus`"):
        BusConfig(zenoh_config=raw)


def test_paths_in_a_bus_config_file_are_relative_to_it_and_the_command_line_overrides_them(pki, tmp_path):
    import argparse

    from sk8o.busargs import add_bus_arguments

    cfg = pki.root / "laptop.yaml"
    cfg.write_text((SECURE / "operator.yaml").read_text())
    parser = argparse.ArgumentParser()
    add_bus_arguments(parser)
    args = parser.parse_args(["--bus-config", str(cfg), "--connect", "tls/127.0.0.1:7447",
                              "--tls-cert", str(pki.certs / "stranger.pem"),
                              "--tls-key", str(pki.certs / "stranger-key.pem")])
    data, base_dir = bus_config_data(args)
    config = BusConfig.from_dict(data, base_dir)
    assert config.tls.root_ca == (pki.certs / "ca.pem").resolve()
    assert config.tls.certificate == (pki.certs / "stranger.pem").resolve()
    assert config.connect == ("tls/127.0.0.1:7447",)


def test_sk8o_router_reports_a_missing_certificate_in_one_line(tmp_path, capsys):
    from sk8o.cli import main

    with pytest.raises(SystemExit) as exit_:  # the message alone, no traceback, exit 2 (an input error)
        main(["router", "--listen", free_tcp_endpoint("tls"), "--tls-root-ca", str(tmp_path / "ca.pem"),
              "--tls-cert", str(tmp_path / "r.pem"), "--tls-key", str(tmp_path / "r-key.pem")])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.strip() == f"bus config: tls.root_ca: no such file {tmp_path / 'ca.pem'}"


def test_sk8o_router_reports_a_certificate_zenoh_cannot_read_in_one_line(pki, tmp_path, capsys):
    from sk8o.cli import main

    garbage = tmp_path / "router.pem"
    garbage.write_text("not a certificate\n")
    code = main(["router", "--listen", free_tcp_endpoint("tls"), "--tls-root-ca", str(pki.certs / "ca.pem"),
                 "--tls-cert", str(garbage), "--tls-key", str(pki.certs / "router-key.pem")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("sk8o router: cannot start the Zenoh router on tls/127.0.0.1:")
    assert "\n" not in err and "Traceback" not in err


def test_the_help_says_how_to_open_the_router_safely():
    from sk8o.cli import build_parser

    parser = build_parser()
    router = parser._subparsers._group_actions[0].choices["router"].format_help()
    assert "tcp/127.0.0.1:7447" in router and "tls/0.0.0.0:7447" in router and "docs/security.md" in router
    for option in ("--tls-root-ca", "--tls-cert", "--tls-key", "--no-mtls", "--access-control", "--zenoh-config"):
        assert option in router
    topics = parser._subparsers._group_actions[0].choices["topics"].format_help()
    assert "--tls-cert" in topics and "docs/security.md" in topics
