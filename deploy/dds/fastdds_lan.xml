<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS 2.9 profile for a robot spread over several machines on one LAN. OPT-IN ONLY: select it
  on purpose with FASTRTPS_DEFAULT_PROFILES_FILE=<path>/fastdds_lan.xml on every host of the robot.
  Never used by tests or by default: it sends discovery out of the LAN interface.

  Two placeholders, filled in per host (deploy/dds/lan_profile.sh does it; tools/hosts/nadine-hosts
  and deploy/docker/nadine-lan-host call it):
  - 192.168.1.0, the host's own address: the only interface used, and the address it listens on;
  - the locators between the nadine:peers markers: one per robot host (this one included), the
    addresses whose well-known ports discovery announces to.

  Unicast discovery to the listed hosts, no multicast. Debian 12's Fast DDS 2.9.1 has a data race
  in its DDS Security manager: the remote endpoints of a newly discovered participant are matched
  through one shared temporary record (SecurityManager::match_builtin_endpoints), and two
  participants discovered at the same moment on two receive threads (the multicast and the
  unicast discovery port) overwrite each other's. The handshake requests to one of them then go
  to the other's address and it is never authenticated: a service started beside another one on a
  second host stayed unseen for good (the multi-host tests, issue #16; packet captures showed the
  requests missing the peer's port). Fixed upstream in 2.9.2 and 2.10 ("Replaced SecurityManager
  temporary ProxyDatas with ProxyPools", Fast DDS #3362/#3373). With unicast only, every discovery
  and handshake message arrives on one port, so on one thread, and the race cannot happen. It also
  keeps discovery traffic off networks that do not route multicast.

  maxInitialPeersRange 16: each host's participant ids 0..15 are announced to, so up to 16 Fast DDS
  participants per host (a host's services and the tools run on it); raise it for more.

  No shared memory, for the reason configs/dds/fastdds_loopback.xml gives (a SIGKILLed service's
  segments stalled its restarted writers), and because Fast DDS would take shared memory for the
  link between two hosts that share /dev/shm (network namespaces, containers with ipc: host):
  the traffic then bypasses the network it is meant to cross.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_lan</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>16</maxInitialPeersRange>
        <!-- 1 MiB video frames: see configs/dds/fastdds_loopback.xml on buffer sizes. -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>192.168.1.0</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="robot_lan" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>udp_lan</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- Announce every second (default 3 s): Fast DDS 2.9 loses most replies to a newcomer's
               first announcement, so a late joiner waits one period per peer it missed
               (configs/dds/fastdds_loopback.xml). -->
          <discovery_config>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- A unicast discovery locator and none for multicast: Fast DDS then opens no multicast
               discovery port (port 0: the participant's well-known one). -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>192.168.1.0</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <!-- nadine:peers -->
            <locator><udpv4><address>192.168.1.11</address></udpv4></locator>
            <locator><udpv4><address>192.168.1.12</address></udpv4></locator>
            <locator><udpv4><address>192.168.1.13</address></udpv4></locator>
            <!-- /nadine:peers -->
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
