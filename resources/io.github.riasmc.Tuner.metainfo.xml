<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>io.github.riasmc.Tuner</id>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>GPL-3.0-or-later</project_license>
  <name>RIASMC Tuner</name>
  <summary>Tune and monitor an adaptive sliding-mode controller on a lab rig</summary>
  <description>
    <p>
      RIASMC Tuner runs a robust indirect adaptive sliding-mode controller against a
      simulated plant or a lab device (a serial microcontroller board or an EtherCAT
      segment), shows the loop live, lets the operator change the controller's parameters
      while it runs, and records every sample.
    </p>
    <ul>
      <li>Live plots of the reference, the output, the input and the estimates</li>
      <li>An emergency stop that nothing on the screen can delay</li>
      <li>Runs recorded as plain CSV files with their metadata in a JSON sidecar</li>
      <li>A command line for scripted experiments and a live UDP stream for PlotJuggler</li>
    </ul>
  </description>
  <launchable type="desktop-id">riasmc-tuner.desktop</launchable>
  <provides>
    <binary>riasmc-tuner</binary>
    <binary>riasmc-serial-sim</binary>
    <binary>riasmc-ethercat-sim</binary>
  </provides>
  <categories>
    <category>Science</category>
    <category>Engineering</category>
  </categories>
  <keywords>
    <keyword>control</keyword>
    <keyword>adaptive</keyword>
    <keyword>sliding mode</keyword>
  </keywords>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.1.0" date="2026-12-12">
      <description>
        <p>First release: the controller, the simulated rigs, serial and EtherCAT devices.</p>
      </description>
    </release>
  </releases>
</component>
