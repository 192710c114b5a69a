<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' 'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>
<nta>
	<declaration>// The closed loop of SEMANTICS.md section 3, exported by circa-verify.
// plan: handover-split.yaml
// times are integers in ticks of 1/1 s
// e0/e1 are the episode clocks y and z; each location's name ends in the one playing y.
clock x_alarm_missed, e0, e1;</declaration>
	<template>
		<name>P</name>
		<!-- alarm=nil, mode=a -->
		<location id="id0" x="0" y="0">
			<name>alarm_nil__mode_a__no_ghost__e0</name>
		</location>
		<!-- alarm=T, mode=a -->
		<location id="id1" x="200" y="0">
			<name>alarm_T__mode_a__no_ghost__e0</name>
			<label kind="invariant">e0 &lt;= 9</label>
		</location>
		<!-- alarm=nil, mode=b -->
		<location id="id2" x="400" y="0">
			<name>alarm_nil__mode_b__no_ghost__e0</name>
		</location>
		<!-- alarm=T, mode=b -->
		<location id="id3" x="600" y="0">
			<name>alarm_T__mode_b__no_ghost__e0</name>
			<label kind="invariant">e0 &lt;= 9</label>
		</location>
		<!-- alarm=T, mode=b [ghost of ack-a (rule 0) pending] -->
		<location id="id4" x="800" y="0">
			<name>alarm_T__mode_b__ghost_ack_a_r0__e1</name>
			<label kind="invariant">e1 &lt;= 9 &amp;&amp; e0 &lt;= 9</label>
		</location>
		<!-- FAILURE -->
		<location id="id5" x="1000" y="0">
			<name>failure</name>
		</location>
		<init ref="id0"/>
		<!-- alarm-on: event -->
		<transition>
			<source ref="id0"/>
			<target ref="id1"/>
			<label kind="assignment">x_alarm_missed = 0, e0 = 0</label>
		</transition>
		<!-- switch-mode: event -->
		<transition>
			<source ref="id0"/>
			<target ref="id2"/>
		</transition>
		<!-- switch-mode: event -->
		<transition>
			<source ref="id1"/>
			<target ref="id3"/>
			<label kind="assignment">e0 = 0</label>
		</transition>
		<!-- switch-mode: event, ghost created -->
		<transition>
			<source ref="id1"/>
			<target ref="id4"/>
			<label kind="assignment">e1 = 0</label>
		</transition>
		<!-- alarm-missed: temporal -->
		<transition>
			<source ref="id1"/>
			<target ref="id5"/>
			<label kind="guard">x_alarm_missed &gt;= 10</label>
		</transition>
		<!-- ack-a: action -->
		<transition>
			<source ref="id1"/>
			<target ref="id0"/>
			<label kind="assignment">e0 = 0</label>
		</transition>
		<!-- alarm-on: event -->
		<transition>
			<source ref="id2"/>
			<target ref="id3"/>
			<label kind="assignment">x_alarm_missed = 0, e0 = 0</label>
		</transition>
		<!-- alarm-missed: temporal -->
		<transition>
			<source ref="id3"/>
			<target ref="id5"/>
			<label kind="guard">x_alarm_missed &gt;= 10</label>
		</transition>
		<!-- ack-b: action -->
		<transition>
			<source ref="id3"/>
			<target ref="id2"/>
			<label kind="assignment">e0 = 0</label>
		</transition>
		<!-- alarm-missed: temporal -->
		<transition>
			<source ref="id4"/>
			<target ref="id5"/>
			<label kind="guard">x_alarm_missed &gt;= 10</label>
		</transition>
		<!-- ack-a: ghost (inappropriate) -->
		<transition>
			<source ref="id4"/>
			<target ref="id5"/>
		</transition>
	</template>
	<system>system P;</system>
</nta>
