<?xml version="1.0"?>
<!--
  swarmgcs dialect: common.xml plus the few messages cooperative control needs that common.xml
  lacks. Message ids 52500-52509 (the next free range after csAirLink, per pymavlink's all.xml).
  Regenerate the Python module with: python -m gcs.link.dialect.build
-->
<mavlink>
  <include>common.xml</include>
  <version>3</version>
  <dialect>0</dialect>
  <messages>
    <message id="52500" name="SWARM_ACCEL_SEQUENCE">
      <description>Receding-horizon control sequence for a ground vehicle (chapter 6.2.5.2): the planned horizontal accelerations, element k applying from time_usec + k*dt_ms on the vehicle's clock. The vehicle keeps the newest sequence in its control-input buffer and executes it while later sequences are delayed or lost.</description>
      <field type="uint8_t" name="target_system">System ID</field>
      <field type="uint8_t" name="target_component">Component ID</field>
      <field type="uint64_t" name="time_usec" units="us">Vehicle time (time since boot, simulated) at which element 0 applies.</field>
      <field type="uint32_t" name="plan_id">Monotonic plan number from the control center.</field>
      <field type="uint16_t" name="dt_ms" units="ms">Duration of each element.</field>
      <field type="uint8_t" name="count">Number of valid elements (1..8).</field>
      <field type="float[8]" name="acc_n" units="m/s/s">North acceleration per element.</field>
      <field type="float[8]" name="acc_e" units="m/s/s">East acceleration per element.</field>
    </message>
    <message id="52501" name="SWARM_SEQUENCE_STATUS">
      <description>Ground vehicle report of its control-input buffer: which plan and element it executes, and how often it ran past the newest plan it had.</description>
      <field type="uint64_t" name="time_usec" units="us">Vehicle time.</field>
      <field type="uint32_t" name="plan_id">Plan being executed (0: none).</field>
      <field type="uint8_t" name="element">Element of that plan being executed.</field>
      <field type="uint8_t" name="buffered">Plans held in the buffer.</field>
      <field type="uint32_t" name="delayed_steps">Control steps executed from an older plan because the current one had not arrived.</field>
      <field type="uint32_t" name="starved_steps">Control steps with no valid plan at all (vehicle decelerated).</field>
    </message>
    <message id="52502" name="SWARM_SEARCH_OBS">
      <description>Search sensor observation (chapter 6.3): the grid cells inside the sensor footprint and, per cell, whether the sensor reported a target (true detections and false alarms alike; the control center cannot tell them apart). Cells are row-major indices i*cells_y + j. A footprint larger than 60 cells is split into parts with the same seq.</description>
      <field type="uint64_t" name="time_usec" units="us">Vehicle time of the observation.</field>
      <field type="uint32_t" name="seq">Observation number from this vehicle.</field>
      <field type="float" name="pos_n" units="m">Vehicle north position at the observation.</field>
      <field type="float" name="pos_e" units="m">Vehicle east position at the observation.</field>
      <field type="uint8_t" name="part">Part index (0-based).</field>
      <field type="uint8_t" name="parts">Number of parts for this seq.</field>
      <field type="uint8_t" name="count">Valid cells in this part (0..60).</field>
      <field type="uint16_t[60]" name="cells">Observed cell indices.</field>
      <field type="uint8_t[8]" name="detected">Bitmask over cells[]: bit k of byte k/8 set when cell k reported a detection.</field>
    </message>
  </messages>
</mavlink>
