<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' 'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>
<nta>
	<declaration>// The closed loop of SEMANTICS.md section 3, exported by circa-verify.
// plan: ghost.yaml
// times are integers in ticks of 1/1 s
// e0/e1 are the episode clocks y and z; each location's name ends in the one playing y.
clock x_burn_out, e0, e1;</declaration>
	<template>
		<name>P</name>
		<!-- light=nil -->
		<location id="id0" x="0" y="0">
			<name>light_nil__no_ghost__e0</name>
		</location>
		<!-- light=T -->
		<location id="id1" x="200" y="0">
			<name>light_T__no_ghost__e0</name>
			<label kind="invariant">e0 &lt;= 2</label>
		</location>
		<!-- light=nil [ghost of switch-off (rule 0) pending] -->
		<location id="id2" x="400" y="0">
			<name>light_nil__ghost_switch_off_r0__e1</name>
			<label kind="invariant">e0 &lt;= 2</label>
		</location>
		<!-- FAILURE -->
		<location id="id3" x="600" y="0">
			<name>failure</name>
		</location>
		<!-- light=T [ghost of switch-off (rule 0) pending] -->
		<location id="id4" x="800" y="0">
			<name>light_T__ghost_switch_off_r0__e1</name>
			<label kind="invariant">e1 &lt;= 2 &amp;&amp; e0 &lt;= 2</label>
		</location>
		<init ref="id0"/>
		<!-- light-on: event -->
		<transition>
			<source ref="id0"/>
			<target ref="id1"/>
			<label kind="assignment">x_burn_out = 0, e0 = 0</label>
		</transition>
		<!-- light-flickers-off: event -->
		<transition>
			<source ref="id1"/>
			<target ref="id0"/>
			<label kind="assignment">e0 = 0</label>
		</transition>
		<!-- light-flickers-off: event, ghost created -->
		<transition>
			<source ref="id1"/>
			<target ref="id2"/>
			<label kind="assignment">e1 = 0</label>
		</transition>
		<!-- burn-out: temporal -->
		<transition>
			<source ref="id1"/>
			<target ref="id3"/>
			<label kind="guard">x_burn_out &gt;= 10</label>
		</transition>
		<!-- switch-off: action -->
		<transition>
			<source ref="id1"/>
			<target ref="id0"/>
			<label kind="assignment">e0 = 0</label>
		</transition>
		<!-- light-on: event -->
		<transition>
			<source ref="id2"/>
			<target ref="id4"/>
			<label kind="assignment">x_burn_out = 0, e1 = 0</label>
		</transition>
		<!-- switch-off: ghost (inappropriate) -->
		<transition>
			<source ref="id2"/>
			<target ref="id3"/>
		</transition>
		<!-- light-flickers-off: event -->
		<transition>
			<source ref="id4"/>
			<target ref="id2"/>
			<label kind="assignment">e1 = 0</label>
		</transition>
		<!-- burn-out: temporal -->
		<transition>
			<source ref="id4"/>
			<target ref="id3"/>
			<label kind="guard">x_burn_out &gt;= 10</label>
		</transition>
		<!-- switch-off: ghost -->
		<transition>
			<source ref="id4"/>
			<target ref="id0"/>
			<label kind="assignment">e0 = 0</label>
		</transition>
	</template>
	<system>system P;</system>
</nta>
