<!-- The objects of scenes/mitsuba/textured-env.xml and textured-sky.xml (included by them): a
     rectangle and a turned sphere, both diffuse with the reflectance of ../textures/tiles.png, and a
     checkerboard floor panel. pbrt-v4's twin: scenes/pbrt/textured-objects.pbrt. -->
<scene version="3.0.0">
	<texture type="bitmap" id="tiles">
		<string name="filename" value="../textures/tiles.png"/>
		<string name="filter_type" value="nearest"/>
	</texture>

	<bsdf type="twosided" id="tiled">
		<bsdf type="diffuse">
			<ref name="reflectance" id="tiles"/>
		</bsdf>
	</bsdf>

	<shape type="rectangle">
		<transform name="to_world">
			<translate x="-1"/>
		</transform>
		<ref id="tiled"/>
	</shape>

	<shape type="sphere">
		<float name="radius" value="0.6"/>
		<transform name="to_world">
			<rotate x="1" angle="-60"/>
			<translate x="0.9" y="0.2" z="0.5"/>
		</transform>
		<ref id="tiled"/>
	</shape>

	<!-- The floor panel: the rectangle turned to face +y (its uv as Mitsuba's), then scaled and lowered. -->
	<shape type="rectangle">
		<transform name="to_world">
			<rotate x="1" angle="-90"/>
			<scale x="2" z="1"/>
			<translate y="-1.2"/>
		</transform>
		<bsdf type="twosided">
			<bsdf type="diffuse">
				<texture type="checkerboard" name="reflectance">
					<rgb name="color0" value="0.8, 0.7, 0.2"/>
					<rgb name="color1" value="0.1, 0.2, 0.6"/>
					<transform name="to_uv">
						<scale x="2" y="2"/>
					</transform>
				</texture>
			</bsdf>
		</bsdf>
	</shape>
</scene>
