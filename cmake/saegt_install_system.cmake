# Runs at install time (install(CODE) in the top-level CMakeLists.txt): fills this prefix's paths
# into the systemd units, the sysusers.d and tmpfiles.d entries and the settings file, and
# installs them. CMAKE_INSTALL_PREFIX is the prefix being installed to (cmake --install --prefix,
# or /usr for the Debian package; DESTDIR is applied by file(INSTALL)). The configuration lives in
# /etc/saegt for the prefix /usr, else in <prefix>/etc/saegt.
#
# In: SAEGT_SYSTEMD_SOURCE (deploy/systemd), SAEGT_DEFAULT_SCENARIO, SAEGT_STAGE (a build-tree
# directory), SAEGT_REL_BINDIR, SAEGT_REL_DATADIR, SAEGT_REL_DOCDIR.
set(prefix "${CMAKE_INSTALL_PREFIX}")
if(prefix STREQUAL "/usr")
  set(SAEGT_CONFDIR "/etc/saegt")
else()
  set(SAEGT_CONFDIR "${prefix}/etc/saegt")
endif()
set(SAEGT_BINDIR "${prefix}/${SAEGT_REL_BINDIR}")
set(SAEGT_DATADIR "${prefix}/${SAEGT_REL_DATADIR}")
set(SAEGT_DOCDIR "${prefix}/${SAEGT_REL_DOCDIR}")

# A staging directory of this install's own: installs to different prefixes (or DESTDIRs, as
# cpack's) may run at the same time from one build tree.
string(MD5 stage_key "$ENV{DESTDIR}|${prefix}")
set(SAEGT_STAGE "${SAEGT_STAGE}/${stage_key}")
file(REMOVE_RECURSE "${SAEGT_STAGE}")
file(GLOB units RELATIVE "${SAEGT_SYSTEMD_SOURCE}" "${SAEGT_SYSTEMD_SOURCE}/*.service.in")
foreach(unit IN LISTS units)
  string(REGEX REPLACE "\\.in$" "" name "${unit}")
  configure_file("${SAEGT_SYSTEMD_SOURCE}/${unit}" "${SAEGT_STAGE}/units/${name}" @ONLY)
endforeach()
configure_file("${SAEGT_SYSTEMD_SOURCE}/saegt.target" "${SAEGT_STAGE}/units/saegt.target" COPYONLY)
configure_file("${SAEGT_SYSTEMD_SOURCE}/saegt.sysusers" "${SAEGT_STAGE}/sysusers/saegt.conf"
               COPYONLY)
configure_file("${SAEGT_SYSTEMD_SOURCE}/saegt.tmpfiles" "${SAEGT_STAGE}/tmpfiles/saegt.conf"
               @ONLY)
configure_file("${SAEGT_SYSTEMD_SOURCE}/saegt.env" "${SAEGT_STAGE}/etc/saegt.env" @ONLY)
configure_file("${SAEGT_DEFAULT_SCENARIO}" "${SAEGT_STAGE}/etc/scenario.yaml" COPYONLY)

file(GLOB staged_units "${SAEGT_STAGE}/units/*")
file(INSTALL ${staged_units} DESTINATION "${prefix}/lib/systemd/system")
file(INSTALL "${SAEGT_STAGE}/sysusers/saegt.conf" DESTINATION "${prefix}/lib/sysusers.d")
file(INSTALL "${SAEGT_STAGE}/tmpfiles/saegt.conf" DESTINATION "${prefix}/lib/tmpfiles.d")
file(INSTALL "${SAEGT_STAGE}/etc/saegt.env" "${SAEGT_STAGE}/etc/scenario.yaml"
     DESTINATION "${SAEGT_CONFDIR}" FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ)
file(REMOVE_RECURSE "${SAEGT_STAGE}")
