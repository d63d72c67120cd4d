// Links the system's IPOPT (Debian: coinor-libipopt-dev, which scripts/setup.sh installs).
//
// Only `-lipopt` (shared) and its directory: the shared library names its own dependencies
// (LAPACK, BLAS, MUMPS, libgfortran). Debian's ipopt.pc lists them as for a static link,
// `-llapack -lblas`, whose unversioned `.so` only liblapack-dev and libblas-dev install, so
// linking what pkg-config says fails without those.
fn main() {
    let ipopt = match pkg_config::Config::new()
        .atleast_version("3.11")
        .cargo_metadata(false)
        .probe("ipopt")
    {
        Ok(ipopt) => ipopt,
        Err(e) => {
            panic!(
                "IPOPT not found by pkg-config ({e}): run scripts/setup.sh (coinor-libipopt-dev)"
            )
        }
    };
    for dir in &ipopt.link_paths {
        println!("cargo:rustc-link-search=native={}", dir.display());
    }
    println!("cargo:rustc-link-lib=dylib=ipopt");
}
