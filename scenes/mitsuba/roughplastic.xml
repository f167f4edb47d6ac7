<!-- Mitsuba 3's roughplastic: its defaults (beckmann, alpha 0.1, polypropylene over air) on the
     left sphere, GGX with the nonlinear colour shift on the right one, a black rough plastic
     (Mitsuba's own example: beckmann, int_ior 1.61, only the coating) on the cube and a rough
     GGX coat over the back wall's checkerboard. roughplastic.json is its twin in the renderer's JSON format
     (the same scene: their images agree within noise, tests/readers/test_rough_plastic_scene.cpp).
     render scenes/mitsuba/roughplastic.xml -D spp=64 -o roughplastic.exr -->
<scene version="3.0.0">
	<default name="spp" value="16"/>

	<integrator type="path">
		<integer name="max_depth" value="5"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="40"/>
		<string name="fov_axis" value="x"/>
		<transform name="to_world">
			<lookat origin="0, 1, 6" target="0, 0, 0" up="0, 1, 0"/>
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="$spp"/>
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="160"/>
			<integer name="height" value="120"/>
			<rfilter type="box"/>
		</film>
	</sensor>

	<!-- Floor: the unit rectangle turned to face +y, scaled, then lowered. -->
	<shape type="rectangle">
		<transform name="to_world">
			<rotate x="1" angle="-90"/>
			<scale value="2"/>
			<translate y="-1"/>
		</transform>
		<bsdf type="twosided">
			<bsdf type="diffuse">
				<rgb name="reflectance" value="0.6, 0.6, 0.55"/>
			</bsdf>
		</bsdf>
	</shape>

	<!-- Back wall: the unit rectangle (normal +z) scaled and moved back. -->
	<shape type="rectangle">
		<transform name="to_world">
			<scale x="2" y="1.5"/>
			<translate value="0 0.5 -2"/>
		</transform>
		<bsdf type="twosided">
			<bsdf type="roughplastic">
				<string name="distribution" value="ggx"/>
				<float name="alpha" value="0.3"/>
				<string name="int_ior" value="bk7"/>
				<texture type="checkerboard" name="diffuse_reflectance">
					<rgb name="color0" value="0.3, 0.4, 0.6"/>
					<rgb name="color1" value="0.6, 0.5, 0.2"/>
					<transform name="to_uv">
						<scale x="4" y="3"/>
					</transform>
				</texture>
			</bsdf>
		</bsdf>
	</shape>

	<shape type="cube">
		<transform name="to_world">
			<scale value="0.4"/>
			<translate x="1.3" y="-0.6" z="-0.6"/>
		</transform>
		<bsdf type="twosided">
			<bsdf type="roughplastic">
				<string name="distribution" value="beckmann"/>
				<float name="int_ior" value="1.61"/>
				<rgb name="diffuse_reflectance" value="0"/>
			</bsdf>
		</bsdf>
	</shape>

	<shape type="sphere">
		<point name="center" x="-0.9" y="-0.4" z="0.4"/>
		<float name="radius" value="0.6"/>
		<bsdf type="twosided">
			<bsdf type="roughplastic">
				<rgb name="diffuse_reflectance" value="0.8, 0.25, 0.1"/>
			</bsdf>
		</bsdf>
	</shape>

	<shape type="sphere">
		<point name="center" x="0.5" y="-0.5" z="0.6"/>
		<float name="radius" value="0.5"/>
		<bsdf type="twosided">
			<bsdf type="roughplastic">
				<string name="distribution" value="ggx"/>
				<float name="alpha" value="0.05"/>
				<boolean name="nonlinear" value="true"/>
				<rgb name="diffuse_reflectance" value="0.2, 0.7, 0.3"/>
				<rgb name="specular_reflectance" value="0.8"/>
			</bsdf>
		</bsdf>
	</shape>

	<!-- A small spherical area light. -->
	<shape type="sphere">
		<point name="center" value="0.5, 1.6, 0.8"/>
		<float name="radius" value="0.15"/>
		<emitter type="area">
			<rgb name="radiance" value="20, 18, 15"/>
		</emitter>
	</shape>

	<emitter type="point">
		<point name="position" x="-2" y="3" z="2"/>
		<rgb name="intensity" value="6"/>
	</emitter>

	<emitter type="constant">
		<rgb name="radiance" value="0.1"/>
	</emitter>
</scene>
