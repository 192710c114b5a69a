<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' 'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>
<nta>
	<declaration>// The closed loop of SEMANTICS.md section 3, exported by circa-verify.
// plan: iru-margin.yaml
// times are integers in ticks of 1/2 s
// e0/e1 are the episode clocks y and z; each location's name ends in the one playing y.
clock x_iru_warms, x_insertion_begins, x_lost_in_space, e0, e1;</declaration>
	<template>
		<name>P</name>
		<!-- iru=off, phase=cruise -->
		<location id="id0" x="0" y="0">
			<name>iru_off__phase_cruise__no_ghost__e0</name>
			<label kind="invariant">e0 &lt;= 4</label>
		</location>
		<!-- iru=off, phase=insertion -->
		<location id="id1" x="200" y="0">
			<name>iru_off__phase_insertion__no_ghost__e0</name>
			<label kind="invariant">e0 &lt;= 4</label>
		</location>
		<!-- iru=warming, phase=cruise -->
		<location id="id2" x="400" y="0">
			<name>iru_warming__phase_cruise__no_ghost__e0</name>
			<label kind="invariant">x_iru_warms &lt;= 16</label>
		</location>
		<!-- FAILURE -->
		<location id="id3" x="600" y="0">
			<name>failure</name>
		</location>
		<!-- iru=warming, phase=insertion -->
		<location id="id4" x="800" y="0">
			<name>iru_warming__phase_insertion__no_ghost__e0</name>
			<label kind="invariant">x_iru_warms &lt;= 16</label>
		</location>
		<!-- iru=ready, phase=cruise -->
		<location id="id5" x="1000" y="0">
			<name>iru_ready__phase_cruise__no_ghost__e0</name>
		</location>
		<!-- iru=ready, phase=insertion -->
		<location id="id6" x="1200" y="0">
			<name>iru_ready__phase_insertion__no_ghost__e0</name>
		</location>
		<init ref="id0"/>
		<!-- insertion-begins: temporal -->
		<transition>
			<source ref="id0"/>
			<target ref="id1"/>
			<label kind="guard">x_insertion_begins &gt;= 18</label>
			<label kind="assignment">x_lost_in_space = 0</label>
		</transition>
		<!-- power-iru: action -->
		<transition>
			<source ref="id0"/>
			<target ref="id2"/>
			<label kind="assignment">x_iru_warms = 0, e0 = 0</label>
		</transition>
		<!-- lost-in-space: temporal -->
		<transition>
			<source ref="id1"/>
			<target ref="id3"/>
			<label kind="guard">x_lost_in_space &gt;= 3</label>
		</transition>
		<!-- power-iru: action -->
		<transition>
			<source ref="id1"/>
			<target ref="id4"/>
			<label kind="assignment">x_iru_warms = 0, e0 = 0</label>
		</transition>
		<!-- iru-warms: reliable-temporal -->
		<transition>
			<source ref="id2"/>
			<target ref="id5"/>
			<label kind="guard">x_iru_warms &gt;= 10</label>
		</transition>
		<!-- insertion-begins: temporal -->
		<transition>
			<source ref="id2"/>
			<target ref="id4"/>
			<label kind="guard">x_insertion_begins &gt;= 18</label>
			<label kind="assignment">x_lost_in_space = 0</label>
		</transition>
		<!-- iru-warms: reliable-temporal -->
		<transition>
			<source ref="id4"/>
			<target ref="id6"/>
			<label kind="guard">x_iru_warms &gt;= 10</label>
		</transition>
		<!-- lost-in-space: temporal -->
		<transition>
			<source ref="id4"/>
			<target ref="id3"/>
			<label kind="guard">x_lost_in_space &gt;= 3</label>
		</transition>
		<!-- insertion-begins: temporal -->
		<transition>
			<source ref="id5"/>
			<target ref="id6"/>
			<label kind="guard">x_insertion_begins &gt;= 18</label>
		</transition>
	</template>
	<system>system P;</system>
</nta>
