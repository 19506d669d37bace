"""Make the certificate authority and the certificates of the two-machine TLS setup (docs/security.md).

Needs the `cryptography` package (in the `[dev]` extra). Every identity is a certificate signed by one
private CA: the router's (a server certificate whose names must match the address the clients connect
to) and one client certificate per identity, whose common name is what the router's access-control
rules (deploy/secure/acl.json5) key on. Keys are ECDSA P-256 in PKCS#8 PEM, written with mode 0600.

    python3 deploy/secure/make_certs.py --router-host robot.local --router-host 192.168.1.10
    python3 deploy/secure/make_certs.py --add operator2=sk8o-operator    # one more, same CA

The CA key signs new identities: keep it off the robot and the laptop once the certificates are made.
"""

from __future__ import annotations

import argparse
import datetime as dt
import ipaddress
import os
import sys
from dataclasses import dataclass
from pathlib import Path

from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

ROBOT_CN = "sk8o-robot"
OPERATOR_CN = "sk8o-operator"
SAFETY_OFFICER_CN = "sk8o-safety-officer"
ROUTER_CN = "sk8o-router"
# file stem -> common name of the client identities the example ACL knows
CLIENTS = {"robot": ROBOT_CN, "operator": OPERATOR_CN, "safety-officer": SAFETY_OFFICER_CN}


@dataclass(frozen=True)
class Identity:
    """A certificate and its private key (PEM bytes)."""

    cert: x509.Certificate
    key: ec.EllipticCurvePrivateKey

    @property
    def cert_pem(self) -> bytes:
        return self.cert.public_bytes(serialization.Encoding.PEM)

    @property
    def key_pem(self) -> bytes:
        return self.key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                      serialization.NoEncryption())

    def write(self, out: Path, stem: str) -> tuple[Path, Path]:
        """Write STEM.pem and STEM-key.pem (the key readable by its owner only)."""
        out.mkdir(parents=True, exist_ok=True)
        cert_path, key_path = out / f"{stem}.pem", out / f"{stem}-key.pem"
        cert_path.write_bytes(self.cert_pem)
        fd = os.open(key_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        with os.fdopen(fd, "wb") as f:
            f.write(self.key_pem)
        os.chmod(key_path, 0o600)
        return cert_path, key_path


def load_identity(cert_path: Path, key_path: Path) -> Identity:
    """An identity written by :meth:`Identity.write` (the CA, to sign one more certificate)."""
    cert = x509.load_pem_x509_certificate(cert_path.read_bytes())
    key = serialization.load_pem_private_key(key_path.read_bytes(), password=None)
    if not isinstance(key, ec.EllipticCurvePrivateKey):
        raise ValueError(f"{key_path}: not an EC private key")
    return Identity(cert, key)


def _name(cn: str) -> x509.Name:
    return x509.Name([x509.NameAttribute(NameOID.ORGANIZATION_NAME, "sk8o"),
                      x509.NameAttribute(NameOID.COMMON_NAME, cn)])


def _validity(builder: x509.CertificateBuilder, days: int) -> x509.CertificateBuilder:
    now = dt.datetime.now(dt.timezone.utc)
    return builder.not_valid_before(now - dt.timedelta(hours=1)).not_valid_after(now + dt.timedelta(days=days))


def make_ca(cn: str = "sk8o-ca", days: int = 3650) -> Identity:
    """A self-signed CA that may sign end-entity certificates only (path length 0)."""
    key = ec.generate_private_key(ec.SECP256R1())
    builder = (x509.CertificateBuilder().subject_name(_name(cn)).issuer_name(_name(cn))
               .public_key(key.public_key()).serial_number(x509.random_serial_number())
               .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
               .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=True, crl_sign=True,
                                            content_commitment=False, key_encipherment=False,
                                            data_encipherment=False, key_agreement=False,
                                            encipher_only=False, decipher_only=False), critical=True)
               .add_extension(x509.SubjectKeyIdentifier.from_public_key(key.public_key()), critical=False))
    return Identity(_validity(builder, days).sign(key, hashes.SHA256()), key)


def make_cert(ca: Identity, cn: str, *, server_names: tuple[str, ...] = (), client: bool = True,
              days: int = 825) -> Identity:
    """An end-entity certificate signed by ``ca``.

    ``server_names`` (DNS names or IP addresses) make it a server certificate for those names, which
    the connecting side checks against the endpoint's host; ``client`` lets it authenticate a client
    (mutual TLS), where the router reads its common name for the access-control rules.
    """
    key = ec.generate_private_key(ec.SECP256R1())
    usages = ([ExtendedKeyUsageOID.SERVER_AUTH] if server_names else []) + (
        [ExtendedKeyUsageOID.CLIENT_AUTH] if client else [])
    if not usages:
        raise ValueError(f"certificate '{cn}' would be neither a server nor a client certificate")
    builder = (x509.CertificateBuilder().subject_name(_name(cn)).issuer_name(ca.cert.subject)
               .public_key(key.public_key()).serial_number(x509.random_serial_number())
               .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
               .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=False, crl_sign=False,
                                            content_commitment=False, key_encipherment=False,
                                            data_encipherment=False, key_agreement=False,
                                            encipher_only=False, decipher_only=False), critical=True)
               .add_extension(x509.ExtendedKeyUsage(usages), critical=False)
               .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(ca.key.public_key()),
                              critical=False))
    if server_names:
        builder = builder.add_extension(x509.SubjectAlternativeName([_san(n) for n in server_names]),
                                        critical=False)
    return Identity(_validity(builder, days).sign(ca.key, hashes.SHA256()), key)


def _san(name: str) -> x509.GeneralName:
    try:
        return x509.IPAddress(ipaddress.ip_address(name))
    except ValueError:
        return x509.DNSName(name)


def make_all(out: Path, router_hosts: tuple[str, ...], days: int = 825,
             clients: dict[str, str] | None = None) -> dict[str, Path]:
    """CA, router and client certificates into ``out``; returns the written paths by name."""
    hosts = tuple(dict.fromkeys(("localhost", "127.0.0.1", *router_hosts)))
    ca = make_ca()
    paths: dict[str, Path] = {}
    paths["ca"], paths["ca-key"] = ca.write(out, "ca")
    # The router's certificate also authenticates it as a client, for a router that peers with another.
    router = make_cert(ca, ROUTER_CN, server_names=hosts, client=True, days=days)
    paths["router"], paths["router-key"] = router.write(out, "router")
    for stem, cn in (clients or CLIENTS).items():
        paths[stem], paths[f"{stem}-key"] = make_cert(ca, cn, days=days).write(out, stem)
    return paths


def _stem_cn(item: str) -> tuple[str, str]:
    stem, sep, cn = item.partition("=")
    if not sep or not stem or not cn or "/" in stem:
        raise ValueError(f"{item!r}: expected STEM=CN, e.g. executive=sk8o-executive")
    return stem, cn


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Make the CA and certificates of the sk8o TLS setup.")
    p.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "certs",
                   help="directory for the PEM files (default deploy/secure/certs)")
    p.add_argument("--router-host", action="append", default=[], metavar="NAME_OR_IP",
                   help="a name or address clients use to reach the router (repeatable); "
                   "localhost and 127.0.0.1 are always included")
    p.add_argument("--client", action="append", default=[], metavar="STEM=CN",
                   help="another client identity, e.g. executive=sk8o-executive (repeatable)")
    p.add_argument("--add", action="append", default=[], metavar="STEM=CN",
                   help="only sign this client certificate with the CA already in --out (repeatable)")
    p.add_argument("--days", type=int, default=825, help="validity of the router and client certificates")
    p.add_argument("--force", action="store_true", help="overwrite an existing CA in --out")
    args = p.parse_args(argv)
    try:
        extra = dict(_stem_cn(item) for item in args.client)
        added = dict(_stem_cn(item) for item in args.add)
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 2
    if added:
        if not (args.out / "ca-key.pem").exists():
            print(f"--add needs the CA in {args.out} (ca.pem, ca-key.pem)", file=sys.stderr)
            return 2
        ca = load_identity(args.out / "ca.pem", args.out / "ca-key.pem")
        for stem, cn in added.items():
            for path in make_cert(ca, cn, days=args.days).write(args.out, stem):
                print(path)
        return 0
    if (args.out / "ca.pem").exists() and not args.force:
        print(f"{args.out / 'ca.pem'} exists: a new CA invalidates every certificate already handed out "
              "(use --force to replace it)", file=sys.stderr)
        return 2
    paths = make_all(args.out, tuple(args.router_host), args.days, {**CLIENTS, **extra})
    for name, path in paths.items():
        print(f"{name:20s} {path}")
    print("Copy ca.pem to every machine, router*.pem and robot*.pem to the robot, operator*.pem to the "
          "laptop; keep ca-key.pem elsewhere.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
