<!-- The materials and lights Mitsuba 3 and pbrt-v4 share, in Mitsuba 3's format: the twin of
     scenes/pbrt/thin-gold.pbrt (their images agree within noise, tests/readers/test_cross_format.cpp).
     The rough sphere's k = 2 sqrt(r) / sqrt(1 - r) is pbrt-v4's conductor of reflectance
     r = (0.9, 0.5, 0.3); the spot's beam_width = cutoff_angle is the hard edge of pbrt-v4's
     conedelta 0; max_depth 6 is pbrt-v4's maxdepth 5.
     render scenes/mitsuba/thin-gold.xml -D spp=256 -o thin-gold.exr -->
<scene version="3.0.0">
	<default name="spp" value="16"/>
	<integrator type="path">
		<integer name="max_depth" value="6"/>
	</integrator>
	<sensor type="perspective">
		<float name="fov" value="35"/>
		<transform name="to_world">
			<lookat origin="0, 2.5, 6" target="0, 0.6, 0" up="0, 1, 0"/>
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="48"/>
			<integer name="height" value="48"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<emitter type="directional">
		<vector name="direction" value="-1, -3, -2"/>
		<rgb name="irradiance" value="1.5, 1.4, 1.2"/>
	</emitter>
	<emitter type="spot">
		<transform name="to_world">
			<lookat origin="-1.5, 3, 1" target="0, 0, 0" up="0, 1, 0"/>
		</transform>
		<float name="cutoff_angle" value="25"/>
		<float name="beam_width" value="25"/>
		<rgb name="intensity" value="20"/>
	</emitter>
	<emitter type="point">
		<point name="position" value="1.5, 1.5, 2.5"/>
		<rgb name="intensity" value="3"/>
	</emitter>

	<!-- Floor: the unit rectangle turned to face +y and scaled to 6 x 6. -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale value="3"/>
			<rotate x="1" angle="-90"/>
		</transform>
		<bsdf type="twosided">
			<bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
		</bsdf>
	</shape>
	<!-- The pane at z = 1, 1.2 x 1.2. -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale value="0.6"/>
			<translate x="0" y="0.6" z="1"/>
		</transform>
		<bsdf type="thindielectric">
			<float name="int_ior" value="1.5"/>
			<float name="ext_ior" value="1"/>
		</bsdf>
	</shape>
	<shape type="sphere">
		<point name="center" value="-0.7, 0.5, -0.5"/>
		<float name="radius" value="0.5"/>
		<bsdf type="twosided">
			<bsdf type="conductor"><string name="material" value="Au"/></bsdf>
		</bsdf>
	</shape>
	<shape type="sphere">
		<point name="center" value="0.8, 0.4, -0.6"/>
		<float name="radius" value="0.4"/>
		<bsdf type="twosided">
			<bsdf type="roughconductor">
				<string name="distribution" value="ggx"/>
				<float name="alpha" value="0.04"/>
				<rgb name="eta" value="1"/>
				<rgb name="k" value="6, 2, 1.3093073"/>
			</bsdf>
		</bsdf>
	</shape>
</scene>
