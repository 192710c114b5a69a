<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' 'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>
<nta>
	<declaration>// The closed loop of SEMANTICS.md section 3, exported by circa-verify.
// plan: fig2.yaml
// times are integers in ticks of 1/1 s
// e0/e1 are the episode clocks y and z; each location's name ends in the one playing y.
clock x_emergency_failure, e0, e1;</declaration>
	<template>
		<name>P</name>
		<location id="id0" x="0" y="0">
			<name>start</name>
			<committed/>
		</location>
		<!-- emergency=T, part-in-gripper=T, robot-position=over-button -->
		<location id="id1" x="200" y="0">
			<name>emergency_T__part_in_gripper_T__robot_position_over_button__no_ghost__e0</name>
		</location>
		<!-- emergency=T, part-in-gripper=nil, robot-position=over-button -->
		<location id="id2" x="400" y="0">
			<name>emergency_T__part_in_gripper_nil__robot_position_over_button__no_ghost__e0</name>
			<label kind="invariant">e0 &lt;= 4</label>
		</location>
		<!-- emergency=nil, part-in-gripper=T, robot-position=over-button -->
		<location id="id3" x="600" y="0">
			<name>emergency_nil__part_in_gripper_T__robot_position_over_button__no_ghost__e0</name>
		</location>
		<!-- emergency=nil, part-in-gripper=nil, robot-position=over-button -->
		<location id="id4" x="800" y="0">
			<name>emergency_nil__part_in_gripper_nil__robot_position_over_button__no_ghost__e0</name>
		</location>
		<!-- FAILURE -->
		<location id="id5" x="1000" y="0">
			<name>failure</name>
		</location>
		<init ref="id0"/>
		<!-- start -->
		<transition>
			<source ref="id0"/>
			<target ref="id1"/>
		</transition>
		<!-- start -->
		<transition>
			<source ref="id0"/>
			<target ref="id2"/>
		</transition>
		<!-- start -->
		<transition>
			<source ref="id0"/>
			<target ref="id3"/>
		</transition>
		<!-- start -->
		<transition>
			<source ref="id0"/>
			<target ref="id4"/>
		</transition>
		<!-- emergency-failure: temporal -->
		<transition>
			<source ref="id1"/>
			<target ref="id5"/>
			<label kind="guard">x_emergency_failure &gt;= 30</label>
		</transition>
		<!-- emergency-failure: temporal -->
		<transition>
			<source ref="id2"/>
			<target ref="id5"/>
			<label kind="guard">x_emergency_failure &gt;= 30</label>
		</transition>
		<!-- push-emergency-button: action -->
		<transition>
			<source ref="id2"/>
			<target ref="id4"/>
			<label kind="assignment">e0 = 0</label>
		</transition>
		<!-- emergency-alert: event -->
		<transition>
			<source ref="id3"/>
			<target ref="id1"/>
			<label kind="assignment">x_emergency_failure = 0</label>
		</transition>
		<!-- emergency-alert: event -->
		<transition>
			<source ref="id4"/>
			<target ref="id2"/>
			<label kind="assignment">x_emergency_failure = 0, e0 = 0</label>
		</transition>
	</template>
	<system>system P;</system>
</nta>
