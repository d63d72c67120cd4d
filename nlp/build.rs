// Links the system's IPOPT (Debian: coinor-libipopt-dev, which scripts/setup.sh installs).
fn main() {
    if let Err(e) = pkg_config::Config::new().atleast_version("3.11").probe("ipopt") {
        panic!("IPOPT not found by pkg-config ({e}): run scripts/setup.sh (coinor-libipopt-dev)");
    }
}
