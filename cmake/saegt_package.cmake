# The Debian package: `cpack -G DEB` in a build directory (docs/deployment.md). Everything the
# install rules install, under /usr (units in /usr/lib/systemd/system, configuration in
# /etc/saegt as conffiles), the shared-library dependencies found by dpkg-shlibdeps, and
# maintainer scripts that create the saegt user and directories (sysusers.d, tmpfiles.d) and tell
# systemd. Build with tests and benchmarks off for a package (they are not installed anyway).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME saegt)
set(CPACK_PACKAGE_VENDOR "SAEGT developers")
set(CPACK_PACKAGE_CONTACT "SAEGT developers <saegt@example.org>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "SAEGT rover-scout mission service: certified safe exploration and navigation")
set(CPACK_PACKAGE_DESCRIPTION
    "A legged scout explores unknown deformable terrain with proprioceptive measurements only and
certifies where it is safe to walk (SAEGT: Gaussian-process traversability, Lipschitz safe
sets); a wheeled rover plans and drives only inside the certified regions. Simulator, scout,
rover and ground-station services over DDS Security (Fast DDS), systemd units, Foxglove and MCAP
tools.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://example.org/saegt")
# The libraries the executables link (Fast DDS, OMPL, CGAL's GMP/MPFR, OpenSSL, yaml-cpp, libpng,
# cairo, GDAL, libsystemd, ...), with the versions dpkg-shlibdeps reads from them.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# What the maintainer scripts call, besides the libraries.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser, systemd | systemd-standalone-sysusers")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/deploy/debian/conffiles ${PROJECT_SOURCE_DIR}/deploy/debian/postinst
    ${PROJECT_SOURCE_DIR}/deploy/debian/prerm ${PROJECT_SOURCE_DIR}/deploy/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
include(CPack)
