<?xml version="1.0" encoding="UTF-8"?>
<!-- A home-made railML 2.4 sample for ecodrive's import (not from railML.org): the railML 3.2
     sample ../curves-3stations.xml said in railML 2 — one 12 km track, three ocps placed by
     cross sections, gradient changes, radius changes (two arcs), speed changes (one for the
     other direction only, which the line does not read). -->
<railml xmlns="https://www.railml.org/schemas/2018" version="2.4">
  <infrastructure id="is1" name="Altdorf – Neustadt">
    <tracks>
      <track id="tr1" name="Altdorf – Neustadt" type="mainTrack">
        <trackTopology>
          <trackBegin id="tb1" pos="0"><openEnd id="oe1"/></trackBegin>
          <trackEnd id="te1" pos="12000"><openEnd id="oe2"/></trackEnd>
          <crossSections>
            <crossSection id="cs1" pos="0" ocpRef="ocp1"/>
            <crossSection id="cs2" pos="6000" ocpRef="ocp2"/>
            <crossSection id="cs3" pos="12000" ocpRef="ocp3"/>
          </crossSections>
        </trackTopology>
        <trackElements>
          <speedChanges>
            <speedChange id="sc1" pos="0" dir="up" vMax="100"/>
            <speedChange id="sc2" pos="7200" dir="up" vMax="80"/>
            <speedChange id="sc3" pos="12000" dir="down" vMax="60"/>
          </speedChanges>
          <gradientChanges>
            <gradientChange id="gc1" pos="0" slope="0"/>
            <gradientChange id="gc2" pos="2000" slope="8"/>
            <gradientChange id="gc3" pos="6000" slope="-5"/>
          </gradientChanges>
          <radiusChanges>
            <radiusChange id="rc1" pos="0" dir="up" radius="0"/>
            <radiusChange id="rc2" pos="3000" dir="up" radius="-450"/>
            <radiusChange id="rc3" pos="3600" dir="up" radius="0"/>
            <radiusChange id="rc4" pos="9000" dir="up" radius="800"/>
            <radiusChange id="rc5" pos="9600" dir="up" radius="0"/>
          </radiusChanges>
        </trackElements>
      </track>
    </tracks>
    <operationControlPoints>
      <ocp id="ocp1" name="Altdorf"/>
      <ocp id="ocp2" name="Mittelberg"/>
      <ocp id="ocp3" name="Neustadt"/>
    </operationControlPoints>
  </infrastructure>
</railml>
