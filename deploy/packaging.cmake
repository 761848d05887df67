# Debian packages (CPack), from the build folder:  cpack -G DEB   (or ./run package)
#   cooptraj-edge-agent     edge_agent, /etc/cooptraj/edge_agent.yaml, cooptraj-edge-agent@.service
#   cooptraj-fusion-server  fusion_server, /etc/cooptraj/server.yaml, cooptraj-fusion-server.service
#   cooptraj-tools          cooptraj-tools (fusion_server's and edge_agent's offline subcommands),
#                           cooptraj-sim, cooptraj-bag, the simulator's scenarios, DBC files and mappings
#   cooptraj-common         what the others share: DDS profiles, the documented example configs, the
#                           socket-buffer sysctl settings (architecture all)
# Installed with `apt install ./cooptraj-*.deb` on Debian 12: dependencies come from dpkg-shlibdeps.
# The daemons' maintainer scripts (deploy/debian/) add the system user `cooptraj` and its
# state folder /var/lib/cooptraj; the units are hardened and use Type=notify with a watchdog.
include(GNUInstallDirs)

install(TARGETS edge_agent RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT edge-agent)
install(TARGETS fusion_server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT fusion-server)
install(TARGETS cooptraj-tools cooptraj-sim cooptraj-bag RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)

# Configs: /etc/cooptraj (conffiles), the documented examples beside the programs' data.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/deploy/config/edge_agent.yaml ${PROJECT_SOURCE_DIR}/deploy/config/fusion_server.yaml)
file(READ ${PROJECT_SOURCE_DIR}/deploy/config/edge_agent.yaml agent_yaml)
file(READ ${PROJECT_SOURCE_DIR}/deploy/config/fusion_server.yaml server_yaml)
# A config's paths are relative to its file: from /etc/cooptraj the DDS profiles are in
# /usr/share/cooptraj/dds (cooptraj-common), not in ../dds.
foreach(yaml agent_yaml server_yaml)
  if(NOT ${yaml} MATCHES "\n  config_file: \\.\\./dds/")
    message(FATAL_ERROR "deploy/config: no 'dds.config_file: ../dds/...' line to set for the package (${yaml})")
  endif()
  string(REPLACE "../dds/" "/usr/share/cooptraj/dds/" ${yaml} "${${yaml}}")
endforeach()
file(WRITE ${CMAKE_BINARY_DIR}/package/edge_agent.yaml "${agent_yaml}")
install(FILES ${CMAKE_BINARY_DIR}/package/edge_agent.yaml DESTINATION /etc/cooptraj COMPONENT edge-agent)
# The server's table folder moves to its state folder (/etc is read-only for the service).
string(REGEX REPLACE "\n  directory: out( *)#[^\n]*" "\n  directory: /var/lib/cooptraj/output  # folder of the tables (the service's state folder)"
  server_yaml "${server_yaml}")
if(NOT server_yaml MATCHES "directory: /var/lib/cooptraj/output")
  message(FATAL_ERROR "deploy/config/fusion_server.yaml: no 'output.directory: out' line to set for the package")
endif()
file(WRITE ${CMAKE_BINARY_DIR}/package/server.yaml "${server_yaml}")
install(FILES ${CMAKE_BINARY_DIR}/package/server.yaml DESTINATION /etc/cooptraj COMPONENT fusion-server)
install(DIRECTORY deploy/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cooptraj/config COMPONENT common)
install(DIRECTORY deploy/dds DESTINATION ${CMAKE_INSTALL_DATADIR}/cooptraj COMPONENT common)
install(PROGRAMS deploy/security/make-pki.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/cooptraj/security COMPONENT common)
install(DIRECTORY deploy/sim DESTINATION ${CMAKE_INSTALL_DATADIR}/cooptraj COMPONENT tools)
install(FILES deploy/systemd/cooptraj-edge-agent@.service DESTINATION lib/systemd/system COMPONENT edge-agent)
install(FILES deploy/systemd/cooptraj-fusion-server.service DESTINATION lib/systemd/system COMPONENT fusion-server)
install(FILES deploy/systemd/99-cooptraj-sysctl.conf DESTINATION lib/sysctl.d COMPONENT common)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cooptraj)
set(CPACK_PACKAGE_VENDOR "CoopTraj")
set(CPACK_PACKAGE_CONTACT "CoopTraj developers <cooptraj@localhost>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL edge-agent fusion-server tools common)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
set(CPACK_DEBIAN_EDGE-AGENT_PACKAGE_NAME cooptraj-edge-agent)
set(CPACK_DEBIAN_FUSION-SERVER_PACKAGE_NAME cooptraj-fusion-server)
set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME cooptraj-tools)
set(CPACK_DEBIAN_COMMON_PACKAGE_NAME cooptraj-common)
set(CPACK_DEBIAN_COMMON_PACKAGE_ARCHITECTURE all)
set(CPACK_COMPONENT_EDGE-AGENT_DESCRIPTION
  "CoopTraj edge agent: LiDAR, GNSS/INS and CAN on a CAV or roadside unit, detections over DDS")
set(CPACK_COMPONENT_FUSION-SERVER_DESCRIPTION
  "CoopTraj fusion server: agents over DDS in, NGSIM-style map-frame trajectory tables out")
set(CPACK_COMPONENT_COMMON_DESCRIPTION
  "CoopTraj shared files: DDS profiles, documented example configs, socket-buffer sysctl settings")
set(CPACK_COMPONENT_TOOLS_DESCRIPTION
  "CoopTraj offline tools: batch, evaluation, post-processing, exports, simulator, DDS recorder")
set(CPACK_DEBIAN_EDGE-AGENT_PACKAGE_DEPENDS "adduser, cooptraj-common (= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_FUSION-SERVER_PACKAGE_DEPENDS "adduser, cooptraj-common (= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_TOOLS_PACKAGE_DEPENDS "cooptraj-common (= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_FUSION-SERVER_PACKAGE_SUGGESTS "cooptraj-tools")
set(CPACK_DEBIAN_EDGE-AGENT_PACKAGE_SUGGESTS "cooptraj-tools")
set(CPACK_DEBIAN_EDGE-AGENT_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/deploy/debian/edge-agent/conffiles ${PROJECT_SOURCE_DIR}/deploy/debian/postinst
  ${PROJECT_SOURCE_DIR}/deploy/debian/edge-agent/prerm ${PROJECT_SOURCE_DIR}/deploy/debian/postrm)
set(CPACK_DEBIAN_FUSION-SERVER_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/deploy/debian/fusion-server/conffiles ${PROJECT_SOURCE_DIR}/deploy/debian/postinst
  ${PROJECT_SOURCE_DIR}/deploy/debian/fusion-server/prerm ${PROJECT_SOURCE_DIR}/deploy/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
