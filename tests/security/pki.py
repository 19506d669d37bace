"""Real certificates for the security tests, made with deploy/secure/make_certs.py (the shipped tool).

Besides the example's identities: a "stranger" signed by the same CA (authenticated, but named in no
rule) and a "rogue" certificate that claims the robot's name but comes from another CA.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

REPO = Path(__file__).resolve().parents[2]
SECURE = REPO / "deploy" / "secure"
STRANGER_CN = "sk8o-stranger"


def make_certs_module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("sk8o_make_certs", SECURE / "make_certs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@dataclass(frozen=True)
class Pki:
    """The directory that holds certs/ (like deploy/secure) and the identities in it."""

    root: Path

    @property
    def certs(self) -> Path:
        return self.root / "certs"

    def tls(self, stem: str, mtls: bool = True) -> dict:
        """A bus config 'tls' section for the identity ``stem`` (robot, operator, stranger, rogue...)."""
        return {"root_ca": str(self.certs / "ca.pem"), "certificate": str(self.certs / f"{stem}.pem"),
                "private_key": str(self.certs / f"{stem}-key.pem"), "mtls": mtls}


def make_pki(root: Path) -> Pki:
    mc = make_certs_module()
    certs = root / "certs"
    mc.make_all(certs, router_hosts=(), days=2)
    ca = mc.load_identity(certs / "ca.pem", certs / "ca-key.pem")
    mc.make_cert(ca, STRANGER_CN, days=2).write(certs, "stranger")
    rogue_ca = mc.make_ca("rogue-ca", days=2)
    mc.make_cert(rogue_ca, mc.ROBOT_CN, days=2).write(certs, "rogue")
    return Pki(root)

